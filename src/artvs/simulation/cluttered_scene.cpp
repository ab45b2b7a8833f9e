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

// Per mip level an all-255 image of its size: warped with nearest sampling, it marks the pixels a plane covers.
std::vector<cv::Mat> coverage(const std::vector<cv::Mat>& mips) {
  std::vector<cv::Mat> out;
  for (const cv::Mat& m : mips) out.emplace_back(m.size(), CV_8U, cv::Scalar(255));
  return out;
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
  const auto randomCrop = [&] {
    const int x0 = static_cast<int>(rng.below(static_cast<uint64_t>(source.cols - crop_w + 1)));
    const int y0 = static_cast<int>(rng.below(static_cast<uint64_t>(source.rows - crop_h + 1)));
    return cv::Rect(x0, y0, crop_w, crop_h);
  };
  for (int i = 0; i < p.objects; ++i) {
    SceneObject o;
    o.crop = randomCrop();
    // Distractors are other faces of the photograph, never a piece of the target's own texture (a partial copy of
    // the target is the target, for any detector).
    for (int tries = 0; i > 0 && (o.crop & scene.objects.front().crop).area() > 0; ++tries) {
      if (tries == 1000) throw Error("cluttered scene: no distractor crop apart from the target's");
      o.crop = randomCrop();
    }
    o.texture = source(o.crop).clone();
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

ClutteredScene rearrangeDistractors(const ClutteredScene& scene, uint64_t seed, const ClutterParams& p) {
  Rng rng = Rng::forStream(seed, 27);
  ClutteredScene moved = scene;  // the textures are shared (cv::Mat headers), never written
  for (size_t i = 0; i < moved.objects.size(); ++i) {
    if (static_cast<int>(i) == moved.target) continue;
    SceneObject& o = moved.objects[i];
    o.centre = {rng.uniform(-p.spread_x, p.spread_x), rng.uniform(-p.spread_y, p.spread_y)};
    o.yaw = rng.uniform(-M_PI, M_PI);
    o.z = rng.uniform(p.min_z, p.max_z - 0.01);
  }
  return moved;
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
  ground_.coverage = coverage(ground_.mips);
  ground_.origin = {0.5 * scene_.ground_height_m, 0.5 * scene_.ground_width_m, 0};
  ground_.axis_col = {0, -scene_.ground_width_m / g.cols, 0};
  ground_.axis_row = {-scene_.ground_height_m / g.rows, 0, 0};
  for (const SceneObject& o : scene_.objects) {
    if (o.texture.empty() || o.texture.type() != CV_8UC3)
      throw Error("cluttered renderer: an object texture is not non-empty 8-bit BGR");
    if (!(o.width_m > 0 && o.height_m > 0)) throw Error("cluttered renderer: an object has no size");
    Plane plane;
    plane.mips = pyramid(o.texture);
    plane.coverage = coverage(plane.mips);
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
  // A servo loop's frame: no labels, boxes or visible fractions; the caller's buffers are drawn into in place.
  ClutteredFrame f;
  f.image = frame.image;
  f.depth = frame.depth;
  draw(wMc, f, false);
  frame.image = f.image;
  frame.depth = f.depth;
}

ClutteredFrame ClutteredRenderer::render(const Pose& wMc) const {
  ClutteredFrame f;
  draw(wMc, f, true);
  return f;
}

void ClutteredRenderer::draw(const Pose& wMc, ClutteredFrame& out, bool ground_truth) const {
  const cv::Size size(camera_.width, camera_.height);
  const cv::Rect frame_rect({0, 0}, size);
  const Pose cMw = wMc.inverse();
  const Eigen::Matrix3d K = intrinsics(camera_), Kinv = K.inverse();
  out.image.create(size, CV_8UC3);
  out.image.setTo(scene_.outside_bgr);
  out.depth.create(size, CV_32F);
  if (ground_truth) out.labels = cv::Mat::zeros(size, CV_8U);
  std::vector<double> projected(scene_.objects.size(), 0);

  // Inverse depth of a horizontal world plane z = h is affine in the pixel: 1/Z = a . (u, v, 1) with
  // a = n^T K^-1 / d, n the plane normal in the camera frame and d its distance; the camera is above every plane,
  // so 1/Z > 0 where rays meet it.
  auto inverseDepth = [&](double h) -> Eigen::RowVector3d {
    const Eigen::Vector3d n = cMw.linear() * Eigen::Vector3d::UnitZ();
    const double d = n.dot(cMw * Eigen::Vector3d(0, 0, h));
    return n.transpose() * Kinv / d;
  };

  // Scratch images of the warps, kept from frame to frame: a fresh multi-megabyte buffer per plane and frame cost
  // more in page faults than the warps themselves.
  thread_local cv::Mat colour, cover;

  // One textured plane drawn over the frame where it lies in front of the camera; with label > 0 also into the
  // labels. Returns the number of pixels it covers.
  auto drawPlane = [&](const Plane& plane, double h, int label) -> int {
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
    // Only the frame region the plane can cover is drawn: the bounding box of its projected corners when all four
    // lie in front of the camera (an object seen from above), else the whole frame.
    cv::Rect region = frame_rect;
    bool in_front = true;
    double u0 = INFINITY, v0 = INFINITY, u1 = -INFINITY, v1 = -INFINITY;
    for (const auto& [tc, tr] : {std::pair{0, 0}, {base.cols, 0}, {base.cols, base.rows}, {0, base.rows}}) {
      const Eigen::Vector3d p = H * Eigen::Vector3d(tc, tr, 1);
      if (!(p.z() > 0)) {
        in_front = false;
        break;
      }
      u0 = std::min(u0, p.x() / p.z());
      u1 = std::max(u1, p.x() / p.z());
      v0 = std::min(v0, p.y() / p.z());
      v1 = std::max(v1, p.y() / p.z());
    }
    if (in_front) {
      // Two pixels of margin: bilinear and nearest sampling reach past the corners by less.
      const double lo = -1, hi_u = size.width + 1.0, hi_v = size.height + 1.0;
      const cv::Point tl(static_cast<int>(std::floor(std::clamp(u0, lo, hi_u))) - 1,
                         static_cast<int>(std::floor(std::clamp(v0, lo, hi_v))) - 1);
      const cv::Point br(static_cast<int>(std::ceil(std::clamp(u1, lo, hi_u))) + 2,
                         static_cast<int>(std::ceil(std::clamp(v1, lo, hi_v))) + 2);
      region = cv::Rect(tl, br) & frame_rect;
    }
    if (region.empty()) return 0;
    // The warp into the region: pixel (u, v) of the frame is (u - x, v - y) of the region.
    Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
    T(0, 2) = -region.x;
    T(1, 2) = -region.y;
    const Eigen::Matrix3d Hr = T * H * S;
    cv::Matx33d Hcv;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Hcv(i, j) = Hr(i, j);
    cv::warpPerspective(tex, colour, Hcv, region.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::warpPerspective(plane.coverage[static_cast<size_t>(level)], cover, Hcv, region.size(), cv::INTER_NEAREST,
                        cv::BORDER_CONSTANT, 0);
    // Colour and depth where the plane covers the pixel and lies in front of the camera.
    const Eigen::RowVector3d a = inverseDepth(h);
    int covered = 0;
    for (int r = 0; r < region.height; ++r) {
      uchar* on = cover.ptr<uchar>(r);
      const cv::Vec3b* from = colour.ptr<cv::Vec3b>(r);
      cv::Vec3b* to = out.image.ptr<cv::Vec3b>(region.y + r) + region.x;
      float* z = out.depth.ptr<float>(region.y + r) + region.x;
      uchar* labels = label > 0 ? out.labels.ptr<uchar>(region.y + r) + region.x : nullptr;
      const double row_term = a(1) * (region.y + r) + a(2);
      for (int col = 0; col < region.width; ++col) {
        const float inv = static_cast<float>(a(0) * (region.x + col) + row_term);
        if (!on[col] || !(inv > 0)) continue;
        to[col] = from[col];
        z[col] = 1.0f / inv;
        if (labels) labels[col] = static_cast<uchar>(label);
        ++covered;
      }
    }
    return covered;
  };

  // The ground everywhere below the horizon, its texture where it has one; NaN depth above the horizon.
  const Eigen::RowVector3d ground = inverseDepth(0);
  for (int v = 0; v < size.height; ++v) {
    float* z = out.depth.ptr<float>(v);
    const double row_term = ground(1) * v + ground(2);
    for (int u = 0; u < size.width; ++u) {
      const float inv = static_cast<float>(ground(0) * u + row_term);
      z[u] = inv > 0 ? 1.0f / inv : std::numeric_limits<float>::quiet_NaN();
    }
  }
  drawPlane(ground_, 0, 0);
  for (const int i : draw_order_)
    projected[static_cast<size_t>(i)] =
        drawPlane(objects_[static_cast<size_t>(i)], scene_.objects[static_cast<size_t>(i)].z, ground_truth ? i + 1 : 0);
  if (!ground_truth) return;
  out.boxes.clear();
  out.visible.clear();
  for (size_t i = 0; i < scene_.objects.size(); ++i) {
    const cv::Mat m = out.labels == static_cast<int>(i + 1);
    const int visible = cv::countNonZero(m);
    out.boxes.push_back(visible > 0 ? cv::Rect2d(cv::boundingRect(m)) : cv::Rect2d());
    out.visible.push_back(projected[i] > 0 ? visible / projected[i] : 0.0);
  }
}

}  // namespace artvs
