#include "artvs/simulation/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

// Horizontal bands that may each sample their own mip level (SIMULATION.md "Rendering": the level matches the
// local minification).
constexpr int kBands = 12;
// The warp runs in thinner strips, each over the columns the poster can touch in it: warpPerspective's
// per-pixel border path for rays outside the texture is several times slower than a fill with the ground grey.
constexpr int kStrips = 36;
// Margin (px) around the projected poster outline, covering the bilinear blend with the ground at its edge.
constexpr double kOutlineMargin = 3.0;
// Mip levels stop once the texture's short side would fall below this many texels.
constexpr int kMinMipSide = 8;

Eigen::Matrix3d intrinsicMatrix(const CameraIntrinsics& camera) {
  Eigen::Matrix3d K;
  K << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  return K;
}

// Homography from continuous texture coordinates (col, row) of level 0, texel centres at +0.5, to image pixels
// (pixel centres at integers, as in the pinhole model): x = K cRw (origin + col a_col + row a_row) + K ctw.
Eigen::Matrix3d textureToImage(const PosterScene& scene, const CameraIntrinsics& camera, const Pose& cMw) {
  const Eigen::Vector3d origin = posterPointFromTexel(scene, 0, 0);
  const Eigen::Vector3d a_col = posterPointFromTexel(scene, 1, 0) - origin;
  const Eigen::Vector3d a_row = posterPointFromTexel(scene, 0, 1) - origin;
  Eigen::Matrix3d M;
  M.col(0) = cMw.linear() * a_col;
  M.col(1) = cMw.linear() * a_row;
  M.col(2) = cMw * origin;
  return intrinsicMatrix(camera) * M;
}

// Texels of level 0 per image pixel at pixel (u, v): the longer of the two screen derivatives of the texture
// coordinate (the OpenGL rule for choosing a mip level). `G` maps pixels to texture coordinates.
double minificationAt(const Eigen::Matrix3d& G, double u, double v) {
  const Eigen::Vector3d p = G * Eigen::Vector3d(u, v, 1.0);
  const double w = p.z();
  const Eigen::Vector2d d_du = (G.block<2, 1>(0, 0) * w - p.head<2>() * G(2, 0)) / (w * w);
  const Eigen::Vector2d d_dv = (G.block<2, 1>(0, 1) * w - p.head<2>() * G(2, 1)) / (w * w);
  return std::max(d_du.norm(), d_dv.norm());
}

// Texture coordinates of pixel (u, v) when its ray meets the poster in front of the camera.
bool hitsPoster(const Eigen::Matrix3d& G, const PosterScene& scene, double u, double v, double& col, double& row) {
  const Eigen::Vector3d p = G * Eigen::Vector3d(u, v, 1.0);
  if (p.z() <= 0) return false;  // w = 1 / depth (see render): the plane is behind the camera
  col = p.x() / p.z();
  row = p.y() / p.z();
  return col >= 0 && row >= 0 && col <= scene.texture.cols && row <= scene.texture.rows;
}

// World ray directions along one image row, affine in the column u: d(u) = d0 + u du.
struct RowRays {
  float dx0, dy0, dz0, dxu, dyu, dzu;
};

// The camera relative to the two planes: k = plane height - camera height, so that Z = k / d_z.
struct PlaneDepths {
  float camera_x, camera_y, half_x, half_y, poster_k, ground_k;
};

// Depth of one row: the poster's where the ray meets it in front of the camera, else the ground's, else NaN.
// Plain arguments by value and no branches, so that the compiler vectorises it.
// cppcheck-suppress passedByValue
void depthRow(const RowRays ray, const PlaneDepths planes, const int width, float* __restrict depth) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int u = 0; u < width; ++u) {
    const auto fu = static_cast<float>(u);
    const float inv_dz = 1.0f / (ray.dz0 + fu * ray.dzu);
    const float z_poster = planes.poster_k * inv_dz, z_ground = planes.ground_k * inv_dz;
    const float x = planes.camera_x + z_poster * (ray.dx0 + fu * ray.dxu);
    const float y = planes.camera_y + z_poster * (ray.dy0 + fu * ray.dyu);
    const bool on_poster = (z_poster > 0) & (std::abs(x) <= planes.half_x) & (std::abs(y) <= planes.half_y);
    depth[u] = on_poster ? z_poster : (z_ground > 0 ? z_ground : nan);
  }
}

// Columns of the rows [y0, y1] that the convex quad (projected poster outline) covers, widened by the margin and
// clipped to [0, width); empty when the quad misses those rows.
cv::Range quadColumns(const std::array<Eigen::Vector2d, 4>& quad, double y0, double y1, int width) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d& a = quad[i];
    const Eigen::Vector2d& b = quad[(i + 1) % 4];
    if (a.y() >= y0 && a.y() <= y1) lo = std::min(lo, a.x()), hi = std::max(hi, a.x());
    for (const double y : {y0, y1}) {
      if ((a.y() - y) * (b.y() - y) >= 0) continue;
      const double x = a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
      lo = std::min(lo, x), hi = std::max(hi, x);
    }
  }
  if (lo > hi) return {0, 0};
  const int first = std::clamp(static_cast<int>(std::floor(lo - kOutlineMargin)), 0, width);
  const int last = std::clamp(static_cast<int>(std::ceil(hi + kOutlineMargin)) + 1, 0, width);
  return {first, std::max(first, last)};
}

}  // namespace

int levelForMinification(double texels_per_pixel, int level_count) {
  const int level = static_cast<int>(std::lround(std::log2(std::max(texels_per_pixel, 1e-12))));
  return std::clamp(level, 0, level_count - 1);
}

std::vector<cv::Mat> buildMipmaps(const cv::Mat& texture) {
  // Exact box halvings (INTER_AREA keeps texel centres aligned: level texel i covers level-0 coordinates
  // [i s, (i + 1) s) with s = cols / level cols).
  std::vector<cv::Mat> mipmaps{texture};
  while (std::min(mipmaps.back().cols, mipmaps.back().rows) / 2 >= kMinMipSide) {
    const cv::Mat& prev = mipmaps.back();
    cv::Mat next;
    cv::resize(prev, next, cv::Size((prev.cols + 1) / 2, (prev.rows + 1) / 2), 0, 0, cv::INTER_AREA);
    mipmaps.push_back(next);
  }
  return mipmaps;
}

Renderer::Renderer(const PosterScene& scene, const CameraIntrinsics& camera) : scene_(scene), camera_(camera) {
  if (scene_.texture.empty()) throw Error("renderer: the poster texture is empty");
  if (scene_.texture.type() != CV_8UC3) throw Error("renderer: the poster texture must be 8-bit BGR (CV_8UC3)");
  if (!camera_.valid()) throw Error("renderer: invalid camera intrinsics");
  mipmaps_ = buildMipmaps(scene_.texture);
}

RenderedFrame Renderer::render(const Pose& wMc) const {
  RenderedFrame frame;
  render(wMc, frame);
  return frame;
}

void Renderer::render(const Pose& wMc, RenderedFrame& frame) const {
  const int width = camera_.width, height = camera_.height;
  frame.image.create(height, width, CV_8UC3);
  frame.depth.create(height, width, CV_32F);
  const Pose cMw = wMc.inverse();
  const Eigen::Matrix3d H = textureToImage(scene_, camera_, cMw);
  // H's third row gives the depth of the poster point, so G = H^-1 (pixel -> texture) has w = 1 / depth:
  // positive exactly where the ray meets the poster plane in front of the camera.
  const Eigen::Matrix3d G = H.inverse();
  const auto level_count = static_cast<int>(mipmaps_.size());

  // The level at the poster centre is the fallback for bands where no sampled ray meets the poster.
  const Eigen::Vector3d centre_px = H * Eigen::Vector3d(0.5 * scene_.texture.cols, 0.5 * scene_.texture.rows, 1.0);
  int fallback_level = 0;
  if (centre_px.z() > 0)
    fallback_level = levelForMinification(
        minificationAt(G, centre_px.x() / centre_px.z(), centre_px.y() / centre_px.z()), level_count);

  std::vector<int> band_level(kBands, fallback_level);
  for (int b = 0; b < kBands; ++b) {
    const int v0 = b * height / kBands, v1 = (b + 1) * height / kBands;
    double log_sum = 0;
    int hits = 0;
    for (int sv = 0; sv < 3; ++sv) {
      const double v = v0 + (v1 - v0 - 1) * sv / 2.0;
      for (int su = 0; su <= 16; ++su) {
        const double u = (width - 1) * su / 16.0;
        double col, row;
        if (!hitsPoster(G, scene_, u, v, col, row)) continue;
        log_sum += std::log2(std::max(minificationAt(G, u, v), 1e-12));
        ++hits;
      }
    }
    if (hits > 0) band_level[static_cast<size_t>(b)] = levelForMinification(std::exp2(log_sum / hits), level_count);
  }

  // The poster outline in the image, usable to bound the warp when all four corners are in front of the camera.
  std::array<Eigen::Vector2d, 4> outline;
  bool outline_valid = true;
  const std::array<Eigen::Vector2d, 4> texture_corners = {
      {{0, 0}, {scene_.texture.cols, 0}, {scene_.texture.cols, scene_.texture.rows}, {0, scene_.texture.rows}}};
  for (size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = H * texture_corners[i].homogeneous();
    outline_valid = outline_valid && p.z() > 1e-9;
    outline[i] = p.hnormalized();
  }

  // Warp each strip straight into its rows of the output, from the mip level of its band. Outside the texture
  // the border value is the ground grey, so the poster edge is blended bilinearly with the ground.
  // The strips run in parallel, each warp on one thread: 36 small parallel warps in a row cost more in thread
  // hand-offs than in warping (2.4x a bare full-frame warp at the desired pose, against 1.07x this way).
  cv::parallel_for_(cv::Range(0, kStrips), [&](const cv::Range& strips) {
    for (int k = strips.start; k < strips.end; ++k) {
      const int v0 = k * height / kStrips, v1 = (k + 1) * height / kStrips;
      cv::Mat rows = frame.image.rowRange(v0, v1);
      const cv::Range cols = outline_valid ? quadColumns(outline, v0 - kOutlineMargin, v1 - 1 + kOutlineMargin, width)
                                           : cv::Range(0, width);
      rows.colRange(0, cols.start).setTo(scene_.ground_bgr);
      rows.colRange(cols.end, width).setTo(scene_.ground_bgr);
      if (cols.empty()) continue;
      const int band = std::min(kBands - 1, ((v0 + v1) / 2) * kBands / height);
      const cv::Mat& mip = mipmaps_[static_cast<size_t>(band_level[static_cast<size_t>(band)])];
      const double sx = static_cast<double>(scene_.texture.cols) / mip.cols;
      const double sy = static_cast<double>(scene_.texture.rows) / mip.rows;
      Eigen::Matrix3d level_from_texture;  // level-0 continuous coordinates -> level pixel indices
      level_from_texture << 1 / sx, 0, -0.5, 0, 1 / sy, -0.5, 0, 0, 1;
      Eigen::Matrix3d image_from_strip = Eigen::Matrix3d::Identity();
      image_from_strip(0, 2) = cols.start;
      image_from_strip(1, 2) = v0;
      cv::Mat map;
      cv::eigen2cv(Eigen::Matrix3d(level_from_texture * G * image_from_strip), map);
      cv::Mat strip = rows.colRange(cols);
      cv::warpPerspective(mip, strip, map, strip.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                          scene_.ground_bgr);
    }
  });

  // Depth and visibility, analytic per pixel. A pixel's ray r = K^-1 (u, v, 1) has world direction d = wRc r;
  // it meets the plane z = h at depth Z = (h - C_z) / d_z (Z along the optical axis since r_z = 1).
  const Eigen::Matrix3d wRc = wMc.linear();
  const Eigen::Vector3d C = wMc.translation();
  const Eigen::Vector3d d_du = wRc.col(0) / camera_.fx;  // change of d per pixel along a row
  PlaneDepths planes;
  planes.camera_x = static_cast<float>(C.x());
  planes.camera_y = static_cast<float>(C.y());
  planes.half_x = static_cast<float>(0.5 * scene_.height_m);
  planes.half_y = static_cast<float>(0.5 * scene_.width_m);
  planes.poster_k = static_cast<float>(scene_.poster_z - C.z());
  planes.ground_k = static_cast<float>(scene_.ground_z - C.z());
  const cv::Vec3b ground(cv::saturate_cast<uchar>(scene_.ground_bgr[0]), cv::saturate_cast<uchar>(scene_.ground_bgr[1]),
                         cv::saturate_cast<uchar>(scene_.ground_bgr[2]));
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& range) {
    for (int v = range.start; v < range.end; ++v) {
      const Eigen::Vector3d d0 = wRc * Eigen::Vector3d(-camera_.cx / camera_.fx, (v - camera_.cy) / camera_.fy, 1.0);
      const RowRays ray{static_cast<float>(d0.x()),   static_cast<float>(d0.y()),   static_cast<float>(d0.z()),
                        static_cast<float>(d_du.x()), static_cast<float>(d_du.y()), static_cast<float>(d_du.z())};
      depthRow(ray, planes, width, frame.depth.ptr<float>(v));
      // The homography also maps rays that meet the poster plane BEHIND the camera; such pixels (only on rows
      // that reach above the poster plane's horizon) show the ground colour instead.
      const float dz_last = ray.dz0 + static_cast<float>(width - 1) * ray.dzu;
      if (planes.poster_k * ray.dz0 > 0 && planes.poster_k * dz_last > 0) continue;
      auto* pixels = frame.image.ptr<cv::Vec3b>(v);
      for (int u = 0; u < width; ++u)
        if (!(planes.poster_k / (ray.dz0 + static_cast<float>(u) * ray.dzu) > 0)) pixels[u] = ground;
    }
  });
}

}  // namespace artvs
