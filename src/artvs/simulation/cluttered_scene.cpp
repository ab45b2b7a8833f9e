#include "artvs/simulation/cluttered_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/random.h"

namespace artvs {
namespace {

cv::Mat readImage(const std::string& path) {
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  if (image.empty()) throw Error("cluttered scene: cannot read image '" + path + "'");
  return image;
}

std::vector<cv::Mat> pyramid(const cv::Mat& texture) {
  std::vector<cv::Mat> mips{texture};
  while (std::min(mips.back().cols, mips.back().rows) >= 16) {
    cv::Mat next;
    cv::resize(mips.back(), next, {(mips.back().cols + 1) / 2, (mips.back().rows + 1) / 2}, 0, 0, cv::INTER_AREA);
    mips.push_back(next);
  }
  return mips;
}

Eigen::Matrix3d intrinsics(const CameraIntrinsics& c) {
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return K;
}

}  // namespace

ClutteredScene makeClutteredScene(uint64_t seed, const ClutterParams& p) {
  if (p.objects < 1) throw Error("cluttered scene: at least one object (the target)");
  if (!(p.object_width > 0 && p.object_height > 0 && p.min_z > 0 && p.max_z >= p.min_z + 0.01))
    throw Error("cluttered scene: object sizes and heights must be positive");
  Rng rng = Rng::forStream(seed, 26);
  const cv::Mat source = readImage(p.object_image);
  ClutteredScene scene;
  scene.ground_texture = readImage(p.ground_image);
  // Crops with the objects' aspect, a fifth of the photograph's width: a few faces each.
  const int crop_w = std::max(8, source.cols / 5);
  const int crop_h = std::max(6, static_cast<int>(std::lround(crop_w * p.object_height / p.object_width)));
  if (crop_w > source.cols || crop_h > source.rows) throw Error("cluttered scene: the object image is too small");
  for (int i = 0; i < p.objects; ++i) {
    SceneObject o;
    const int x0 = static_cast<int>(rng.below(static_cast<uint64_t>(source.cols - crop_w + 1)));
    const int y0 = static_cast<int>(rng.below(static_cast<uint64_t>(source.rows - crop_h + 1)));
    o.texture = source(cv::Rect(x0, y0, crop_w, crop_h)).clone();
    o.width_m = p.object_width;
    o.height_m = p.object_height;
    const double sx = i == 0 ? p.target_spread : p.spread_x, sy = i == 0 ? p.target_spread : p.spread_y;
    o.centre = {rng.uniform(-sx, sx), rng.uniform(-sy, sy)};
    o.yaw = rng.uniform(-M_PI, M_PI);
    // The target lies on top (the grasp scenes of the paper: it is reachable); distractors below it overlap one
    // another and the target's surroundings.
    o.z = i == 0 ? p.max_z : rng.uniform(p.min_z, p.max_z - 0.01);
    scene.objects.push_back(std::move(o));
  }
  scene.target = 0;
  return scene;
}

cv::Mat ClutteredFrame::mask(int object) const { return labels == object + 1; }

ClutteredRenderer::ClutteredRenderer(ClutteredScene scene, const CameraIntrinsics& camera)
    : scene_(std::move(scene)), camera_(camera) {
  if (!camera_.valid()) throw Error("cluttered renderer: invalid camera intrinsics");
  if (scene_.ground_texture.empty() || scene_.ground_texture.type() != CV_8UC3)
    throw Error("cluttered renderer: the ground texture must be non-empty 8-bit BGR");
  if (scene_.objects.size() > 254) throw Error("cluttered renderer: at most 254 objects");
  if (scene_.target < 0 || scene_.target >= static_cast<int>(scene_.objects.size()))
    throw Error("cluttered renderer: the target index is not an object");
  // The ground: columns along world -y, rows along world -x (as the poster scene's texture).
  const cv::Mat& g = scene_.ground_texture;
  ground_.mips = pyramid(g);
  ground_.origin = {0.5 * scene_.ground_height_m, 0.5 * scene_.ground_width_m, 0};
  ground_.axis_col = {0, -scene_.ground_width_m / g.cols, 0};
  ground_.axis_row = {-scene_.ground_height_m / g.rows, 0, 0};
  for (const SceneObject& o : scene_.objects) {
    if (o.texture.empty() || o.texture.type() != CV_8UC3)
      throw Error("cluttered renderer: an object texture is not non-empty 8-bit BGR");
    if (!(o.width_m > 0 && o.height_m > 0)) throw Error("cluttered renderer: an object has no size");
    Plane plane;
    plane.mips = pyramid(o.texture);
    const Eigen::Vector3d ax(std::cos(o.yaw), std::sin(o.yaw), 0), ay(-std::sin(o.yaw), std::cos(o.yaw), 0);
    const Eigen::Vector3d centre(o.centre.x(), o.centre.y(), o.z);
    plane.origin = centre - 0.5 * o.width_m * ax - 0.5 * o.height_m * ay;
    plane.axis_col = ax * (o.width_m / o.texture.cols);
    plane.axis_row = ay * (o.height_m / o.texture.rows);
    objects_.push_back(std::move(plane));
  }
  draw_order_.resize(scene_.objects.size());
  std::iota(draw_order_.begin(), draw_order_.end(), 0);
  std::stable_sort(draw_order_.begin(), draw_order_.end(),
                   [&](int a, int b) { return scene_.objects[a].z < scene_.objects[b].z; });
}

void ClutteredRenderer::render(const Pose& wMc, RenderedFrame& frame) const {
  ClutteredFrame f = draw(wMc, false);  // a servo loop's frame: no labels, boxes or visible fractions
  frame.image = std::move(f.image);
  frame.depth = std::move(f.depth);
}

ClutteredFrame ClutteredRenderer::render(const Pose& wMc) const { return draw(wMc, true); }

ClutteredFrame ClutteredRenderer::draw(const Pose& wMc, bool ground_truth) const {
  const cv::Size size(camera_.width, camera_.height);
  const Pose cMw = wMc.inverse();
  const Eigen::Matrix3d K = intrinsics(camera_), Kinv = K.inverse();
  ClutteredFrame out;
  out.image.create(size, CV_8UC3);
  out.image.setTo(scene_.outside_bgr);
  out.depth.create(size, CV_32F);
  if (ground_truth) out.labels = cv::Mat::zeros(size, CV_8U);
  std::vector<double> projected(scene_.objects.size(), 0);

  // Inverse depth of a horizontal world plane z = h is affine in the pixel: 1/Z = n.(K^-1 p) / d with n the plane
  // normal in the camera frame and d its distance; the camera is above every plane, so 1/Z > 0 where rays meet it.
  auto inverseDepth = [&](double h) {
    const Eigen::Vector3d n = cMw.linear() * Eigen::Vector3d::UnitZ();
    const double d = n.dot(cMw * Eigen::Vector3d(0, 0, h));
    const Eigen::RowVector3d a = n.transpose() * Kinv / d;
    cv::Mat inv(size, CV_32F);
    for (int v = 0; v < size.height; ++v) {
      float* row = inv.ptr<float>(v);
      const double base = a(1) * v + a(2);
      for (int u = 0; u < size.width; ++u) row[u] = static_cast<float>(a(0) * u + base);
    }
    return inv;
  };

  // One textured plane drawn over the frame where it lies in front of the camera; returns its coverage mask.
  auto drawPlane = [&](const Plane& plane, double h) {
    Eigen::Matrix3d M;
    M.col(0) = cMw.linear() * plane.axis_col;
    M.col(1) = cMw.linear() * plane.axis_row;
    M.col(2) = cMw * plane.origin;
    const Eigen::Matrix3d H = K * M;  // level-0 texel (col, row) -> pixel
    // Mip level from the minification at the plane's centre (texels per pixel along the longer axis).
    const cv::Mat& base = plane.mips.front();
    const Eigen::Vector3d c = M * Eigen::Vector3d(0.5 * base.cols, 0.5 * base.rows, 1);
    int level = 0;
    if (c.z() > 0) {
      const double texel_m = std::max(plane.axis_col.norm(), plane.axis_row.norm());
      const double pixel_m = c.z() / camera_.fx;
      level = std::clamp(static_cast<int>(std::floor(std::log2(std::max(pixel_m / texel_m, 1.0)))), 0,
                         static_cast<int>(plane.mips.size()) - 1);
    }
    const cv::Mat& tex = plane.mips[static_cast<size_t>(level)];
    // OpenCV indexes texel centres at integers, the plane's texel coordinates put them at +0.5: level-l index i is
    // level-0 coordinate (i + 0.5) s.
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    S(0, 0) = static_cast<double>(base.cols) / tex.cols;
    S(1, 1) = static_cast<double>(base.rows) / tex.rows;
    S(0, 2) = 0.5 * S(0, 0);
    S(1, 2) = 0.5 * S(1, 1);
    cv::Matx33d Hcv;
    const Eigen::Matrix3d Hl = H * S;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Hcv(i, j) = Hl(i, j);
    cv::Mat colour, cover;
    cv::warpPerspective(tex, colour, Hcv, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::warpPerspective(cv::Mat(tex.size(), CV_8U, cv::Scalar(255)), cover, Hcv, size, cv::INTER_NEAREST,
                        cv::BORDER_CONSTANT, 0);
    const cv::Mat inv = inverseDepth(h);
    cover &= inv > 0;  // only where the plane is in front of the camera
    colour.copyTo(out.image, cover);
    cv::Mat depth;
    cv::divide(1.0, inv, depth, CV_32F);
    depth.copyTo(out.depth, cover);
    return cover;
  };

  // The ground everywhere below the horizon, its texture where it has one; NaN depth above the horizon.
  const cv::Mat ground_inv = inverseDepth(0);
  out.depth.setTo(std::numeric_limits<float>::quiet_NaN());
  cv::Mat ground_depth;
  cv::divide(1.0, ground_inv, ground_depth, CV_32F);
  ground_depth.copyTo(out.depth, ground_inv > 0);
  drawPlane(ground_, 0);
  for (const int i : draw_order_) {
    const cv::Mat cover = drawPlane(objects_[static_cast<size_t>(i)], scene_.objects[static_cast<size_t>(i)].z);
    if (!ground_truth) continue;
    projected[static_cast<size_t>(i)] = cv::countNonZero(cover);
    out.labels.setTo(i + 1, cover);
  }
  if (!ground_truth) return out;
  for (size_t i = 0; i < scene_.objects.size(); ++i) {
    const cv::Mat m = out.labels == static_cast<int>(i + 1);
    const int visible = cv::countNonZero(m);
    out.boxes.push_back(visible > 0 ? cv::Rect2d(cv::boundingRect(m)) : cv::Rect2d());
    out.visible.push_back(projected[i] > 0 ? visible / projected[i] : 0.0);
  }
  return out;
}

}  // namespace artvs
