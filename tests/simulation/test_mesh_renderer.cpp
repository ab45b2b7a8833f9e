// The 3D mesh renderer (Embree ray casting) against independent references: the planar renderer on the poster
// scene built as two quads (colour close pixel-wise, depth equal), analytic ray-cylinder and ray-sphere depth, and
// masks that follow the occlusion order.
#include <cmath>
#include <optional>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/mesh_renderer.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

// A camera at `eye` whose optical axis points at `target`, image y as close to `down` as the axis allows.
Pose lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& down) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = down.cross(z).normalized();
  Pose wMc = Pose::Identity();
  wMc.linear().col(0) = x;
  wMc.linear().col(1) = z.cross(x);
  wMc.linear().col(2) = z;
  wMc.translation() = eye;
  return wMc;
}

CameraIntrinsics smallCamera() { return {400, 400, 160, 120, 320, 240}; }

// The camera-frame ray of pixel (u, v) in world coordinates, z = 1 in the camera frame.
Eigen::Vector3d rayOf(const Pose& wMc, const CameraIntrinsics& k, int u, int v) {
  return wMc.linear() * Eigen::Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
}

// Smallest positive root of a t^2 + b t + c = 0.
std::optional<double> nearestRoot(double a, double b, double c) {
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return std::nullopt;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  if (t > 0) return t;
  return std::nullopt;
}

}  // namespace

TEST(MeshRenderer, PosterAsTwoQuadsMatchesThePlanarRenderer) {
  const PosterScene scene = loadPosterScene();
  const CameraIntrinsics camera = simulationCamera();
  const Renderer planar(scene, camera);
  TexturedMesh ground = quadMesh({-50, -50, scene.ground_z}, {100, 0, 0}, {0, 100, 0});
  ground.colour = cv::Vec3b(128, 128, 128);
  const Eigen::Vector3d origin = posterPointFromTexel(scene, 0, 0);
  TexturedMesh poster = quadMesh(origin, posterPointFromTexel(scene, scene.texture.cols, 0) - origin,
                                 posterPointFromTexel(scene, 0, scene.texture.rows) - origin);
  poster.texture = scene.texture;
  poster.object_id = 2;
  const MeshRenderer mesh({ground, poster}, camera);
  PoseSamplerParams params;
  params.count = 500;
  const auto starts = sampleInitialPoses(params);
  for (const Pose& wMc : {desiredCameraPose(), starts[0].wMc, starts[7].wMc, starts[130].wMc}) {
    const RenderedFrame a = planar.render(wMc);
    RenderedFrame b;
    mesh.render(wMc, b);
    ASSERT_EQ(b.mask.type(), CV_16U);
    // Away from the poster's outline (the planar renderer blends its edge with the ground), colour and depth.
    cv::Mat on_poster = b.mask == 2, inner;
    cv::erode(on_poster, inner, cv::Mat::ones(5, 5, CV_8U));
    ASSERT_GT(cv::countNonZero(inner), 10000);
    cv::Mat diff;
    cv::absdiff(a.image, b.image, diff);
    diff = diff.reshape(1, diff.rows);
    cv::Mat inner3;
    cv::repeat(inner.reshape(1, inner.rows), 1, 3, inner3);
    inner3 = inner3.reshape(1, diff.rows);
    std::vector<int> hist(256, 0);
    int n = 0;
    double sum = 0;
    for (int r = 0; r < diff.rows; ++r)
      for (int c = 0; c < diff.cols; ++c)
        if (inner.at<uint8_t>(r, c / 3)) {
          const int d = diff.at<uint8_t>(r, c);
          ++hist[static_cast<size_t>(d)];
          sum += d;
          ++n;
        }
    int p99 = 0;
    for (int acc = 0; p99 < 255 && acc + hist[static_cast<size_t>(p99)] < 0.99 * n; ++p99)
      acc += hist[static_cast<size_t>(p99)];
    EXPECT_LT(sum / n, wMc.isApprox(desiredCameraPose()) ? 0.2 : 1.5) << "mean colour difference on the poster";
    EXPECT_LE(p99, 12) << "99th percentile of the colour difference on the poster";
    // Depth equal wherever both see a surface; NaN in the same places. Rays that graze the poster's edge may meet
    // the poster in one renderer and the ground 1 cm below in the other (float rounding differs between builds):
    // the 2-pixel band around the outline is left out.
    cv::Mat outline;
    cv::dilate(on_poster, outline, cv::Mat::ones(5, 5, CV_8U));
    outline &= ~inner;
    int compared = 0;
    for (int r = 0; r < a.depth.rows; ++r)
      for (int c = 0; c < a.depth.cols; ++c) {
        if (outline.at<uint8_t>(r, c)) continue;
        const float za = a.depth.at<float>(r, c), zb = b.depth.at<float>(r, c);
        if (std::isnan(za) || std::isnan(zb)) {
          ASSERT_EQ(std::isnan(za), std::isnan(zb)) << r << "," << c;
          continue;
        }
        ASSERT_NEAR(za, zb, 2e-6 * za + 1e-6) << r << "," << c;
        ++compared;
      }
    EXPECT_GT(compared, a.depth.rows * a.depth.cols / 2);
  }
}

TEST(MeshRenderer, CylinderDepthIsTheAnalyticIntersection) {
  const double radius = 0.05, height = 0.2;
  const int segments = 720;
  TexturedMesh cylinder = cylinderMesh(radius, height, segments, Pose::Identity());
  cylinder.object_id = 7;
  const CameraIntrinsics k = smallCamera();
  const MeshRenderer renderer({cylinder}, k);
  const Pose wMc = lookAt({0.4, 0.1, 0.1}, {0, 0, 0.1}, {0, 0, -1});
  RenderedFrame f;
  renderer.render(wMc, f);
  const Eigen::Vector3d C = wMc.translation();
  // A facet lies inside the true surface by at most r (1 - cos(pi / segments)).
  const double facet = radius * (1 - std::cos(M_PI / segments)) / 0.2;  // / the ray's slant at the silhouette
  int hits = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = rayOf(wMc, k, u, v);
      const auto t = nearestRoot(d.x() * d.x() + d.y() * d.y(), 2 * (C.x() * d.x() + C.y() * d.y()),
                                 C.x() * C.x() + C.y() * C.y() - radius * radius);
      const bool analytic = t && C.z() + *t * d.z() >= 0 && C.z() + *t * d.z() <= height;
      const uint16_t id = f.mask.at<uint16_t>(v, u);
      if (!analytic) {
        if (id != 0) {
          EXPECT_LT(std::abs(d.x() * C.y() - d.y() * C.x()) / std::hypot(d.x(), d.y()), radius * 1.01);
        }
        continue;
      }
      // Rays grazing the silhouette may slip between the facets and the true surface.
      const double b =
          std::abs(d.x() * C.y() - d.y() * C.x()) / std::hypot(d.x(), d.y());  // ray's distance to the axis
      if (b > radius * 0.98) continue;
      ASSERT_EQ(id, 7) << u << "," << v;
      ASSERT_NEAR(f.depth.at<float>(v, u), *t, facet + 1e-5) << u << "," << v;
      ++hits;
    }
  EXPECT_GT(hits, 5000);
}

TEST(MeshRenderer, SphereDepthIsTheAnalyticIntersection) {
  const Eigen::Vector3d centre(0.02, -0.01, 0.1);
  const double radius = 0.06;
  TexturedMesh sphere = sphereMesh(centre, radius, 256, 512);
  sphere.object_id = 3;
  const CameraIntrinsics k = smallCamera();
  const MeshRenderer renderer({sphere}, k);
  const Pose wMc = lookAt({0.1, 0.05, 0.5}, centre, {1, 0, 0});
  RenderedFrame f;
  renderer.render(wMc, f);
  const Eigen::Vector3d C = wMc.translation() - centre;
  const double facet = radius * (1 - std::cos(M_PI / 256));
  int hits = 0;
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d = rayOf(wMc, k, u, v);
      const auto t = nearestRoot(d.squaredNorm(), 2 * C.dot(d), C.squaredNorm() - radius * radius);
      const double b = C.cross(d).norm() / d.norm();  // the ray's distance to the centre
      if (!t) {
        if (b > radius * 1.01) {
          EXPECT_EQ(f.mask.at<uint16_t>(v, u), 0) << u << "," << v;
        }
        continue;
      }
      if (b > radius * 0.98) continue;  // grazing rays: facets against the true surface
      ASSERT_EQ(f.mask.at<uint16_t>(v, u), 3) << u << "," << v;
      ASSERT_NEAR(f.depth.at<float>(v, u), *t, 5 * facet + 1e-5) << u << "," << v;
      ++hits;
    }
  EXPECT_GT(hits, 5000);
  // Nothing behind the sphere: background colour, NaN depth, mask 0 in the corner.
  EXPECT_EQ(f.mask.at<uint16_t>(0, 0), 0);
  EXPECT_TRUE(std::isnan(f.depth.at<float>(0, 0)));
  EXPECT_EQ(f.image.at<cv::Vec3b>(0, 0), cv::Vec3b(128, 128, 128));
}

TEST(MeshRenderer, MasksAndDepthFollowTheOcclusionOrder) {
  // Two overlapping spheres above a table, seen from above: the nearer one wins where they overlap, whatever the
  // order of the meshes.
  TexturedMesh table = quadMesh({-0.5, -0.5, 0}, {1, 0, 0}, {0, 1, 0});
  table.object_id = 1;
  table.colour = cv::Vec3b(40, 80, 120);
  TexturedMesh low = sphereMesh({0, 0, 0.05}, 0.05, 64, 128);
  low.object_id = 2;
  low.colour = cv::Vec3b(200, 0, 0);
  TexturedMesh high = sphereMesh({0.03, 0, 0.12}, 0.04, 64, 128);
  high.object_id = 3;
  high.colour = cv::Vec3b(0, 200, 0);
  const CameraIntrinsics k = smallCamera();
  const Pose wMc = lookAt({0, 0, 0.6}, {0, 0, 0}, {1, 0, 0});
  for (const auto& order : {std::vector<TexturedMesh>{table, low, high}, std::vector<TexturedMesh>{high, low, table}}) {
    const MeshRenderer renderer(order, k);
    RenderedFrame f;
    renderer.render(wMc, f);
    // The top of the higher sphere, whose ray passes through the lower sphere's silhouette too.
    const Eigen::Vector2d top = k.project(wMc.inverse() * Eigen::Vector3d(0.03, 0, 0.16));
    const int u = static_cast<int>(std::lround(top.x())), v = static_cast<int>(std::lround(top.y()));
    EXPECT_EQ(f.mask.at<uint16_t>(v, u), 3);
    EXPECT_EQ(f.image.at<cv::Vec3b>(v, u), cv::Vec3b(0, 200, 0));
    EXPECT_NEAR(f.depth.at<float>(v, u), 0.44, 1e-3);
    // The lower sphere where the higher one does not cover it, the table beyond both, nothing past the table.
    const Eigen::Vector2d low_only = k.project(wMc.inverse() * Eigen::Vector3d(-0.03, 0, 0.1));
    EXPECT_EQ(f.mask.at<uint16_t>(static_cast<int>(low_only.y()), static_cast<int>(low_only.x())), 2);
    EXPECT_EQ(f.mask.at<uint16_t>(5, 5), 1);
    EXPECT_NEAR(f.depth.at<float>(5, 5), 0.6, 1e-4);
  }
  const MeshRenderer far_view({low}, k);
  RenderedFrame f;
  far_view.render(lookAt({0, 0, 0.6}, {0, 0, 0}, {1, 0, 0}), f);
  EXPECT_EQ(f.mask.at<uint16_t>(5, 5), 0);
}

TEST(MeshRenderer, BadMeshesAndCamerasAreRefused) {
  TexturedMesh m = quadMesh({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  EXPECT_NO_THROW(validateMesh(m));
  TexturedMesh bad = m;
  bad.triangles.emplace_back(0, 1, 4);
  EXPECT_THROW(validateMesh(bad), Error);
  bad = m;
  bad.uv.pop_back();
  EXPECT_THROW(validateMesh(bad), Error);
  bad = m;
  bad.vertices[0].x() = NAN;
  EXPECT_THROW(validateMesh(bad), Error);
  bad = m;
  bad.texture = cv::Mat(4, 4, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(validateMesh(bad), Error);
  bad = m;
  bad.object_id = 0;
  EXPECT_THROW(validateMesh(bad), Error);
  EXPECT_THROW(MeshRenderer({bad}, smallCamera()), Error);
  EXPECT_THROW(MeshRenderer({m}, CameraIntrinsics{}), Error);
  EXPECT_THROW(revolutionMesh({{0.1, 0}}, 16, Pose::Identity()), Error);
  EXPECT_THROW(sphereMesh({0, 0, 0}, -1, 8, 8), Error);
  // No meshes at all: every pixel is background.
  const MeshRenderer empty({}, smallCamera());
  RenderedFrame f;
  empty.render(Pose::Identity(), f);
  EXPECT_EQ(cv::countNonZero(f.mask), 0);
}

TEST(MeshRenderer, LightingShadesByTheSmoothNormalAndAddsHighlights) {
  TexturedMesh ball = sphereMesh({0, 0, 0}, 0.1, 64, 128);
  ball.colour = cv::Vec3b(100, 100, 100);
  const CameraIntrinsics k = smallCamera();
  const Pose above = lookAt({0, 0, 1}, {0, 0, 0}, {1, 0, 0});
  MeshLighting light;
  light.enabled = true;
  light.towards_light = {0, 0, 1};
  light.ambient = 0.5;
  light.diffuse = 0.5;
  auto render = [&](const TexturedMesh& mesh, const MeshLighting& l) {
    const MeshRenderer renderer({mesh}, k, {0, 0, 0}, l);
    RenderedFrame f;
    renderer.render(above, f);
    return f;
  };
  // The sphere's top faces the light (gain 1); near its silhouette the normal is horizontal (gain 0.5).
  RenderedFrame f = render(ball, light);
  const Eigen::Vector2d flank = k.project(above.inverse() * Eigen::Vector3d(0.099, 0, 0.014));
  EXPECT_NEAR(f.image.at<cv::Vec3b>(120, 160)[0], 100, 1);
  EXPECT_NEAR(f.image.at<cv::Vec3b>(static_cast<int>(flank.y()), static_cast<int>(flank.x()))[0], 57, 6);
  light.intensity = 0.5;
  EXPECT_NEAR(render(ball, light).image.at<cv::Vec3b>(120, 160)[0], 50, 1);
  light.intensity = 1;
  TexturedMesh glossy = ball;
  glossy.specular = 0.8f;
  EXPECT_EQ(render(glossy, light).image.at<cv::Vec3b>(120, 160)[0], 255);  // the highlight, mirrored to the camera
  // Off (the default), the albedo as it is.
  EXPECT_EQ(render(glossy, MeshLighting{}).image.at<cv::Vec3b>(120, 160)[0], 100);
  light.towards_light = Eigen::Vector3d::Zero();
  EXPECT_THROW(render(ball, light), Error);
}

TEST(MeshRenderer, RepeatedTexturesWrapAndClampedOnesDoNot) {
  cv::Mat stripes(1, 2, CV_8UC3);
  stripes.at<cv::Vec3b>(0, 0) = cv::Vec3b(0, 0, 0);
  stripes.at<cv::Vec3b>(0, 1) = cv::Vec3b(255, 255, 255);
  TexturedMesh quad = quadMesh({-0.1, -0.1, 0}, {0.2, 0, 0}, {0, 0.2, 0});
  quad.texture = stripes;
  for (auto& uv : quad.uv) uv *= 2;  // two periods across the quad
  const CameraIntrinsics k = smallCamera();
  const Pose above = lookAt({0, 0, 0.5}, {0, 0, 0}, {0, 1, 0});
  auto valueAt = [&](const MeshRenderer& r, double x) {
    RenderedFrame f;
    r.render(above, f);
    const Eigen::Vector2d p = k.project(above.inverse() * Eigen::Vector3d(x, 0, 0));
    return f.image.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())), static_cast<int>(std::lround(p.x())))[0];
  };
  quad.repeat = true;
  const MeshRenderer repeated({quad}, k);
  // Texel centres of each period at 1/4 and 3/4 of it: black, white, black, white across the quad.
  EXPECT_LT(valueAt(repeated, -0.075), 30);
  EXPECT_GT(valueAt(repeated, -0.025), 225);
  EXPECT_LT(valueAt(repeated, 0.025), 30);
  EXPECT_GT(valueAt(repeated, 0.075), 225);
  quad.repeat = false;  // clamped: the second period is the edge texel, white
  const MeshRenderer clamped({quad}, k);
  EXPECT_GT(valueAt(clamped, 0.025), 225);
}
