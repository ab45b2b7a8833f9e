#include "artvs/simulation/tabletop_scene.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/random.h"

namespace artvs {

std::string categoryName(ObjectCategory c) { return c == ObjectCategory::Bottle ? "bottle" : "box"; }

std::string backgroundName(TableBackground b) {
  switch (b) {
    case TableBackground::Wood: return "wood";
    case TableBackground::Foil: return "foil";
    case TableBackground::Kraft: return "kraft";
    case TableBackground::Towel: return "towel";
  }
  return "?";
}

ObjectCategory parseCategory(const std::string& name) {
  if (name == "bottle") return ObjectCategory::Bottle;
  if (name == "box") return ObjectCategory::Box;
  throw Error("unknown object category '" + name + "' (expected bottle or box)");
}

TableBackground parseBackground(const std::string& name) {
  for (const auto b : {TableBackground::Wood, TableBackground::Foil, TableBackground::Kraft, TableBackground::Towel})
    if (backgroundName(b) == name) return b;
  throw Error("unknown table background '" + name + "' (expected wood, foil, kraft or towel)");
}

namespace {

constexpr int kInstances = 6;       // 0: the reference, 1-5: the test instances
constexpr int kGlossyInstance = 5;  // the nearly textureless, glossy bottle
// The table: 3.6 x 2.7 m, its texture repeated 3 x 3 (1.2 x 0.9 m a tile, 0.6 mm a texel): no view of the
// benchmark's poses reaches its edge.
constexpr double kTableX = 3.6, kTableY = 2.7;
constexpr float kTableRepeat = 3;

// A crop of the label image, resized to `size`, from the instance's own stream.
cv::Mat labelCrop(const cv::Mat& source, Rng& rng, cv::Size size) {
  const double aspect = static_cast<double>(size.width) / size.height;
  int w = static_cast<int>(source.cols * rng.uniform(0.4, 0.7));
  int h = static_cast<int>(w / aspect);
  if (h > source.rows) h = source.rows, w = static_cast<int>(h * aspect);
  const int x = static_cast<int>(rng.below(static_cast<uint64_t>(source.cols - w + 1)));
  const int y = static_cast<int>(rng.below(static_cast<uint64_t>(source.rows - h + 1)));
  cv::Mat out;
  cv::resize(source(cv::Rect(x, y, w, h)), out, size, 0, 0, cv::INTER_AREA);
  return out;
}

TabletopObject makeBottle(int instance, const Pose& wMo, const cv::Mat& label_source) {
  Rng rng = Rng::forStream(0xB0771E, static_cast<uint64_t>(instance));
  const double r = rng.uniform(0.028, 0.040), length = rng.uniform(0.18, 0.26), neck = rng.uniform(0.011, 0.014);
  const double body_end = rng.uniform(0.55, 0.65) * length;
  const double shoulder_end = std::min(body_end + rng.uniform(0.12, 0.18) * length, 0.85 * length);
  // The profile (radius, distance from the base along the axis): base rim, body, a cosine shoulder, neck, lip.
  std::vector<Eigen::Vector2d> profile = {{0.92 * r, 0.0}, {r, 0.006}, {r, body_end}};
  for (int i = 1; i <= 10; ++i) {
    const double f = i / 10.0;
    profile.emplace_back(neck + (r - neck) * 0.5 * (1 + std::cos(M_PI * f)), body_end + f * (shoulder_end - body_end));
  }
  profile.emplace_back(neck, length - 0.010);
  profile.emplace_back(1.15 * neck, length - 0.008);
  profile.emplace_back(1.15 * neck, length);
  // Lying on the table along the object's x: the revolution axis z' is object x, at the body's radius above it.
  Pose oMr = Pose::Identity();
  oMr.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  oMr.translation() = Eigen::Vector3d(-length / 2, 0, r);
  TabletopObject o;
  o.category = ObjectCategory::Bottle;
  o.instance = instance;
  o.mesh = revolutionMesh(profile, 96, wMo * oMr);
  static const cv::Vec3b glass[kInstances] = {{40, 110, 40},  {30, 70, 120}, {150, 120, 70},
                                              {60, 140, 110}, {90, 90, 160}, {25, 55, 20}};
  o.mesh.colour = glass[instance];
  if (instance == kGlossyInstance) {
    o.mesh.specular = 0.7f;
  } else {
    o.mesh.specular = 0.25f;
    // Texture rows run from the top of the profile down, by arc length (revolutionMesh): the label covers the
    // middle of the body.
    std::vector<double> arc(profile.size(), 0.0);
    for (size_t i = 1; i < profile.size(); ++i) arc[i] = arc[i - 1] + (profile[i] - profile[i - 1]).norm();
    auto row = [&](double along) {  // texture row fraction of the profile point nearest `along` the axis
      size_t best = 0;
      for (size_t i = 0; i < profile.size(); ++i)
        if (std::abs(profile[i].y() - along) < std::abs(profile[best].y() - along)) best = i;
      return 1.0 - arc[best] / arc.back();
    };
    cv::Mat texture(512, 1024, CV_8UC3, cv::Scalar(glass[instance][0], glass[instance][1], glass[instance][2]));
    const int top = static_cast<int>(row(0.9 * body_end) * texture.rows);
    const int bottom = static_cast<int>(row(0.15 * body_end) * texture.rows);
    if (bottom - top > 8)
      labelCrop(label_source, rng, {texture.cols, bottom - top}).copyTo(texture.rowRange(top, bottom));
    o.mesh.texture = texture;
  }
  o.grasp.shape = GraspObject::Shape::Cylinder;
  o.grasp.wMo = wMo;
  o.grasp.radius = r;  // the lip (1.15 x the neck) stays well inside the body radius
  o.grasp.length = length;
  o.grasp.grasp_min = -length / 2 + 0.08 * body_end;  // the body, off its base rim
  o.grasp.grasp_max = -length / 2 + body_end;
  return o;
}

TabletopObject makeBox(int instance, const Pose& wMo, const cv::Mat& label_source) {
  Rng rng = Rng::forStream(0xB0C5, static_cast<uint64_t>(instance));
  const Eigen::Vector3d size(rng.uniform(0.14, 0.22), rng.uniform(0.05, 0.075), rng.uniform(0.04, 0.08));
  TabletopObject o;
  o.category = ObjectCategory::Box;
  o.instance = instance;
  o.mesh = boxMesh(size, wMo);
  o.mesh.texture = labelCrop(label_source, rng, {512, 384});
  o.mesh.specular = 0.1f;
  o.grasp.shape = GraspObject::Shape::Box;
  o.grasp.wMo = wMo;
  o.grasp.size = size;
  o.grasp.grasp_min = -size.x() / 2 + 0.02;
  o.grasp.grasp_max = size.x() / 2 - 0.02;
  return o;
}

// Smooth noise in [0, 1]: uniform noise on a grid `cell` pixels apart, upsampled bicubically.
cv::Mat smoothNoise(cv::Size size, int cell, Rng& rng) {
  cv::Mat grid(std::max(2, size.height / cell + 2), std::max(2, size.width / cell + 2), CV_32F);
  for (int r = 0; r < grid.rows; ++r)
    for (int c = 0; c < grid.cols; ++c) grid.at<float>(r, c) = static_cast<float>(rng.uniform01());
  cv::Mat up;
  cv::resize(grid, up, cv::Size(grid.cols * cell, grid.rows * cell), 0, 0, cv::INTER_CUBIC);
  return up(cv::Rect(0, 0, size.width, size.height)).clone();
}

// out = a + (b - a) * t per pixel, t in [0, 1] (CV_32F), a and b BGR.
cv::Mat blend(const cv::Mat& t, const cv::Vec3f& a, const cv::Vec3f& b) {
  cv::Mat out(t.size(), CV_8UC3);
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const float f = std::clamp(t.at<float>(r, c), 0.0f, 1.0f);
      const cv::Vec3f v = a + (b - a) * f;
      out.at<cv::Vec3b>(r, c) =
          cv::Vec3b(cv::saturate_cast<uchar>(v[0]), cv::saturate_cast<uchar>(v[1]), cv::saturate_cast<uchar>(v[2]));
    }
  return out;
}

// Shading of a height field lit from the upper left: 0.5 + gain (dh/dx + dh/dy), creases and facets.
cv::Mat relief(const cv::Mat& height, float gain) {
  cv::Mat gx, gy;
  cv::Sobel(height, gx, CV_32F, 1, 0, 3);
  cv::Sobel(height, gy, CV_32F, 0, 1, 3);
  return 0.5f + gain * (gx + gy);
}

}  // namespace

cv::Mat tableTexture(TableBackground background, uint64_t seed, cv::Size size) {
  Rng rng = Rng::forStream(seed, 0x7AB1E + static_cast<uint64_t>(background));
  const cv::Mat fine = smoothNoise(size, 2, rng);
  switch (background) {
    case TableBackground::Wood: {  // grain: stripes along the boards, warped by low-frequency noise
      const cv::Mat warp = smoothNoise(size, 256, rng), knots = smoothNoise(size, 64, rng);
      cv::Mat t(size, CV_32F);
      for (int r = 0; r < size.height; ++r)
        for (int c = 0; c < size.width; ++c)
          t.at<float>(r, c) = 0.5f +
                              0.35f * std::sin(2 * static_cast<float>(M_PI) *
                                               (r / 23.0f + 4.0f * warp.at<float>(r, c) + knots.at<float>(r, c))) +
                              0.15f * (fine.at<float>(r, c) - 0.5f);
      return blend(t, {45, 90, 135}, {100, 160, 210});
    }
    case TableBackground::Foil: {  // crumpled: facets of several sizes, strong highlights
      const cv::Mat h =
          smoothNoise(size, 96, rng) * 6.0f + smoothNoise(size, 24, rng) * 2.0f + smoothNoise(size, 6, rng);
      cv::Mat t = relief(h, 2.5f) + 0.1f * (fine - 0.5f);
      return blend(t, {70, 70, 75}, {250, 250, 250});
    }
    case TableBackground::Kraft: {  // brown paper with creases along random lines, and its fibres
      cv::Mat h(size, CV_32F, cv::Scalar(0));
      for (int i = 0; i < 30; ++i) {
        const cv::Point a(static_cast<int>(rng.below(static_cast<uint64_t>(size.width))),
                          static_cast<int>(rng.below(static_cast<uint64_t>(size.height))));
        const cv::Point b(static_cast<int>(rng.below(static_cast<uint64_t>(size.width))),
                          static_cast<int>(rng.below(static_cast<uint64_t>(size.height))));
        cv::line(h, a, b, cv::Scalar(rng.uniform(0.5, 1.0)), 3 + static_cast<int>(rng.below(5)), cv::LINE_AA);
      }
      cv::GaussianBlur(h, h, cv::Size(0, 0), 6);
      h += smoothNoise(size, 128, rng) * 2.0f;
      cv::Mat t = relief(h, 1.5f) + 0.2f * (fine - 0.5f);
      return blend(t, {45, 85, 125}, {110, 165, 205});
    }
    case TableBackground::Towel: {  // a red and white check, woven
      cv::Mat out(size, CV_8UC3);
      for (int r = 0; r < size.height; ++r)
        for (int c = 0; c < size.width; ++c) {
          const int red = ((c / 48) % 2) + ((r / 48) % 2);  // 0 white, 1 pink, 2 red
          const cv::Vec3f base = red == 0   ? cv::Vec3f(235, 235, 235)
                                 : red == 1 ? cv::Vec3f(150, 150, 225)
                                            : cv::Vec3f(50, 50, 200);
          const float weave =
              18.0f * std::sin(c * 2 * static_cast<float>(M_PI) / 6) * std::sin(r * 2 * static_cast<float>(M_PI) / 6) +
              20.0f * (fine.at<float>(r, c) - 0.5f);
          out.at<cv::Vec3b>(r, c) =
              cv::Vec3b(cv::saturate_cast<uchar>(base[0] + weave), cv::saturate_cast<uchar>(base[1] + weave),
                        cv::saturate_cast<uchar>(base[2] + weave));
        }
      return out;
    }
  }
  throw Error("unknown table background");
}

TabletopObject makeTabletopObject(ObjectCategory category, int instance, const Pose& wMo, const cv::Mat& label_source) {
  if (instance < 0 || instance >= kInstances) throw Error("object instance must be 0-5 (0: the reference)");
  if (label_source.empty() || label_source.type() != CV_8UC3) throw Error("the label image must be 8-bit BGR");
  return category == ObjectCategory::Bottle ? makeBottle(instance, wMo, label_source)
                                            : makeBox(instance, wMo, label_source);
}

namespace {

Pose placedAt(double x, double y, double yaw, double table_z) {
  Pose wMo = Pose::Identity();
  wMo.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  wMo.translation() = Eigen::Vector3d(x, y, table_z);
  return wMo;
}

// Radius of the circle that holds an object's footprint.
double footprint(const TabletopObject& o) {
  return o.grasp.shape == GraspObject::Shape::Cylinder ? std::hypot(o.grasp.length, 2 * o.grasp.radius) / 2
                                                       : std::hypot(o.grasp.size.x(), o.grasp.size.y()) / 2;
}

cv::Mat labelSource(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw Error("cannot read the label image '" + path + "'");
  return m;
}

// Places the distractors (categories and instances kept) anew around the target, without overlaps; a distractor
// that finds no free place in 200 draws is left out.
void placeDistractors(TabletopScene& s, std::vector<std::pair<ObjectCategory, int>> kinds, Rng& rng,
                      const TabletopParams& params, const cv::Mat& labels) {
  s.objects.resize(1);
  for (const auto& [category, instance] : kinds) {
    // An instance's size is fixed: its footprint is known before any place is drawn, and the mesh (and its
    // label texture) is built once, where it fits.
    const double radius = footprint(makeTabletopObject(category, instance, Pose::Identity(), labels));
    for (int attempt = 0; attempt < 200; ++attempt) {
      const double x = rng.uniform(-params.spread, params.spread), y = rng.uniform(-params.spread, params.spread);
      const double yaw = rng.uniform(0, M_PI);
      bool free = true;
      for (const auto& other : s.objects)
        free = free && (Eigen::Vector2d(x, y) - other.grasp.wMo.translation().head<2>()).norm() >=
                           radius + footprint(other) + params.min_gap;
      if (!free) continue;
      TabletopObject o = makeTabletopObject(category, instance, placedAt(x, y, yaw, s.table_z), labels);
      o.mesh.object_id = static_cast<uint16_t>(s.objects.size() + 2);
      s.objects.push_back(std::move(o));
      break;
    }
  }
}

}  // namespace

TabletopScene makeTabletopScene(uint64_t seed, const TabletopParams& params) {
  const cv::Mat labels = labelSource(params.label_image);
  Rng rng = Rng::forStream(seed, 0x5CE4E);
  TabletopScene s;
  s.background = params.background;
  s.table = quadMesh({-kTableX / 2, -kTableY / 2, s.table_z}, {kTableX, 0, 0}, {0, kTableY, 0});
  s.table.texture = tableTexture(params.background, seed);
  s.table.repeat = true;
  for (auto& uv : s.table.uv) uv *= kTableRepeat;
  s.table.object_id = 1;
  s.lighting.enabled = true;
  const double tx = rng.uniform(-params.target_spread, params.target_spread);
  const double ty = rng.uniform(-params.target_spread, params.target_spread);
  s.objects.push_back(
      makeTabletopObject(params.category, params.instance, placedAt(tx, ty, rng.uniform(0, M_PI), s.table_z), labels));
  s.objects[0].mesh.object_id = 2;
  std::vector<std::pair<ObjectCategory, int>> kinds;
  for (int i = 0; i < params.distractors; ++i) {
    const ObjectCategory c = rng.uniform01() < 0.5 ? ObjectCategory::Bottle : ObjectCategory::Box;
    int instance = 1 + static_cast<int>(rng.below(kInstances - 1));
    if (c == params.category && instance == params.instance) instance = instance % (kInstances - 1) + 1;
    kinds.emplace_back(c, instance);
  }
  placeDistractors(s, kinds, rng, params, labels);
  return s;
}

TabletopScene moveDistractors(const TabletopScene& scene, uint64_t seed, const TabletopParams& params) {
  TabletopScene s = scene;
  std::vector<std::pair<ObjectCategory, int>> kinds;
  for (size_t i = 1; i < scene.objects.size(); ++i)
    kinds.emplace_back(scene.objects[i].category, scene.objects[i].instance);
  Rng rng = Rng::forStream(seed, 0x3073D);
  placeDistractors(s, kinds, rng, params, labelSource(params.label_image));
  return s;
}

TabletopScene withTestObject(const TabletopScene& scene, int instance, uint64_t seed, double shift, double yaw_deg,
                             const TabletopParams& params) {
  const cv::Mat labels = labelSource(params.label_image);
  const TabletopObject& reference = scene.objects[static_cast<size_t>(scene.target)];
  const Eigen::Vector3d at = reference.grasp.wMo.translation();
  const double yaw0 = std::atan2(reference.grasp.wMo.linear()(1, 0), reference.grasp.wMo.linear()(0, 0));
  Rng rng = Rng::forStream(seed, 0x7E57);
  TabletopScene s = scene;
  const double radius = footprint(makeTabletopObject(reference.category, instance, Pose::Identity(), labels));
  auto fits = [&](double x, double y) {
    for (size_t i = 0; i < s.objects.size(); ++i)
      if (static_cast<int>(i) != s.target &&
          (Eigen::Vector2d(x, y) - s.objects[i].grasp.wMo.translation().head<2>()).norm() <
              radius + footprint(s.objects[i]) + params.min_gap)
        return false;
    return true;
  };
  Pose wMo = reference.grasp.wMo;  // where the reference lay, when no moved place fits
  for (int attempt = 0; attempt < 100; ++attempt) {
    const double r = shift * std::sqrt(rng.uniform01()), a = rng.uniform(0, 2 * M_PI);
    const double yaw = yaw0 + rng.uniform(-yaw_deg, yaw_deg) * M_PI / 180;
    const double x = at.x() + r * std::cos(a), y = at.y() + r * std::sin(a);
    if (fits(x, y)) {
      wMo = placedAt(x, y, yaw, at.z());
      break;
    }
  }
  TabletopObject test = makeTabletopObject(reference.category, instance, wMo, labels);
  test.mesh.object_id = reference.mesh.object_id;
  s.objects[static_cast<size_t>(s.target)] = std::move(test);
  return s;
}

MeshLighting varyLighting(const MeshLighting& lighting, uint64_t seed) {
  Rng rng = Rng::forStream(seed, 0x11647);
  MeshLighting l = lighting;
  l.intensity *= rng.uniform(0.85, 1.15);
  const double heading = rng.uniform(0, 2 * M_PI), tilt = rng.uniform(0, 15) * M_PI / 180;
  const Eigen::Vector3d axis(std::cos(heading), std::sin(heading), 0);
  l.towards_light = Eigen::AngleAxisd(tilt, axis) * lighting.towards_light;
  return l;
}

std::vector<TexturedMesh> sceneMeshes(const TabletopScene& scene) {
  std::vector<TexturedMesh> meshes{scene.table};
  for (const auto& o : scene.objects) meshes.push_back(o.mesh);
  return meshes;
}

}  // namespace artvs
