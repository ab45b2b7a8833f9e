// The renderer: geometry measured in the rendered image, ViSP's vpImageSimulator as a reference, depth and
// visibility, mipmapping (SIMULATION.md "Camera" / "Rendering").
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

#ifdef ARTVS_HAVE_VISP
#include <visp3/core/vpCameraParameters.h>
#include <visp3/core/vpHomogeneousMatrix.h>
#include <visp3/core/vpImage.h>
#include <visp3/robot/vpImageSimulator.h>
#endif

using namespace artvs;

namespace {

// The desired orientation turned by small angles about the camera axes, at a given centre.
Pose poseAt(const Eigen::Vector3d& centre, double rx_deg, double ry_deg, double rz_deg) {
  Pose wMc = desiredCameraPose();
  wMc.linear() = wMc.linear() * Eigen::AngleAxisd(rx_deg * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                 Eigen::AngleAxisd(ry_deg * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                 Eigen::AngleAxisd(rz_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  wMc.translation() = centre;
  return wMc;
}

// A camera at `centre` whose optical axis passes through `target`, image x along world -y when looking straight
// down (as the desired pose), then rolled about the optical axis.
Pose lookAt(const Eigen::Vector3d& centre, const Eigen::Vector3d& target, double roll_deg) {
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = -z.cross(Eigen::Vector3d(-1, 0, 0)).normalized();
  Pose wMc = Pose::Identity();
  wMc.linear().col(0) = x;
  wMc.linear().col(1) = z.cross(x);
  wMc.linear().col(2) = z;
  wMc.translation() = centre;
  return rollAboutOpticalAxis(wMc, roll_deg * M_PI / 180);
}

PosterScene sceneWith(const cv::Mat& texture) {
  PosterScene scene;
  scene.texture = texture;
  return scene;
}

// Bilinear sample of a grey image at (x, y).
double sampleGrey(const cv::Mat& grey, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  auto at = [&](int xx, int yy) { return static_cast<double>(grey.at<uchar>(yy, xx)); };
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// Sub-pixel points where the intensity crosses `level` across the segment a-b (searched along its normal within
// +-radius px), fitted with a line: (point, direction).
cv::Vec4f measureEdge(const cv::Mat& grey, const Eigen::Vector2d& a, const Eigen::Vector2d& b, double level,
                      double radius) {
  const Eigen::Vector2d dir = (b - a).normalized(), normal(-dir.y(), dir.x());
  std::vector<cv::Point2f> points;
  for (int k = 0; k <= 60; ++k) {
    const Eigen::Vector2d p = a + (0.15 + 0.7 * k / 60.0) * (b - a);
    const double step = 0.02;
    double prev = sampleGrey(grey, p.x() - radius * normal.x(), p.y() - radius * normal.y());
    for (double s = -radius + step; s <= radius; s += step) {
      const double cur = sampleGrey(grey, p.x() + s * normal.x(), p.y() + s * normal.y());
      if ((prev - level) * (cur - level) <= 0 && prev != cur) {
        const double t = s - step + step * (level - prev) / (cur - prev);
        points.emplace_back(static_cast<float>(p.x() + t * normal.x()), static_cast<float>(p.y() + t * normal.y()));
        break;
      }
      prev = cur;
    }
  }
  EXPECT_GT(points.size(), 50u);
  cv::Vec4f line;
  cv::fitLine(points, line, cv::DIST_L2, 0, 1e-6, 1e-6);
  return line;
}

Eigen::Vector2d intersect(const cv::Vec4f& l1, const cv::Vec4f& l2) {
  // p1 + s d1 = p2 + t d2
  Eigen::Matrix2d A;
  A << l1[0], -l2[0], l1[1], -l2[1];
  const Eigen::Vector2d rhs(l2[2] - l1[2], l2[3] - l1[3]);
  const Eigen::Vector2d st = A.colPivHouseholderQr().solve(rhs);
  return {l1[2] + st[0] * l1[0], l1[3] + st[0] * l1[1]};
}

double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  diff.convertTo(diff, CV_64F);
  const cv::Scalar mse = cv::mean(diff.mul(diff), mask);
  return 10.0 * std::log10(255.0 * 255.0 / ((mse[0] + mse[1] + mse[2]) / 3.0));
}

}  // namespace

TEST(Renderer, PosterCornersLandWhereThePinholeModelSays) {
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(sceneWith(cv::Mat(1125, 1500, CV_8UC3, cv::Scalar::all(255))), camera);
  PosterScene corners_scene = renderer.scene();
  const std::array<Eigen::Vector3d, 4> world = {
      posterPointFromTexel(corners_scene, 0, 0), posterPointFromTexel(corners_scene, 1500, 0),
      posterPointFromTexel(corners_scene, 1500, 1125), posterPointFromTexel(corners_scene, 0, 1125)};
  double worst = 0;
  for (const Pose& wMc : {lookAt({0.3, -0.2, 1.2}, {0.02, -0.01, 0.01}, 25),
                          lookAt({-0.35, 0.25, 1.3}, {0.0, 0.03, 0.01}, -70), lookAt({0.02, 0.0, 1.1}, {0, 0, 0}, 3)}) {
    const RenderedFrame frame = renderer.render(wMc);
    cv::Mat grey;
    cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
    std::array<Eigen::Vector2d, 4> predicted;
    for (size_t i = 0; i < 4; ++i) {
      predicted[i] = camera.project(wMc.inverse() * world[i]);
      ASSERT_GT(predicted[i].x(), 20);
      ASSERT_LT(predicted[i].x(), camera.width - 20);
      ASSERT_GT(predicted[i].y(), 20);
      ASSERT_LT(predicted[i].y(), camera.height - 20);
    }
    std::array<cv::Vec4f, 4> edges;
    for (size_t i = 0; i < 4; ++i)
      edges[i] = measureEdge(grey, predicted[i], predicted[(i + 1) % 4], 0.5 * (255 + 128), 6.0);
    for (size_t i = 0; i < 4; ++i) {
      const Eigen::Vector2d measured = intersect(edges[(i + 3) % 4], edges[i]);
      worst = std::max(worst, (measured - predicted[i]).norm());
      EXPECT_LT((measured - predicted[i]).norm(), 0.5)
          << "corner " << i << " measured " << measured.transpose() << " predicted " << predicted[i].transpose();
    }
  }
  EXPECT_LT(worst, 0.1);  // measured 0.02 px: a tighter guard against half-texel convention slips
  std::cout << "worst corner error: " << worst << " px\n";
}

TEST(Renderer, TextureCornersKeepTheirPlacesSoTheImageIsNotMirrored) {
  // Coloured blocks in the texture's corners: top-left red, top-right green, bottom-right blue, bottom-left black.
  cv::Mat texture(1125, 1500, CV_8UC3, cv::Scalar::all(255));
  const int s = 150;
  texture(cv::Rect(0, 0, s, s)).setTo(cv::Scalar(0, 0, 255));
  texture(cv::Rect(1500 - s, 0, s, s)).setTo(cv::Scalar(0, 255, 0));
  texture(cv::Rect(1500 - s, 1125 - s, s, s)).setTo(cv::Scalar(255, 0, 0));
  texture(cv::Rect(0, 1125 - s, s, s)).setTo(cv::Scalar(0, 0, 0));
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(sceneWith(texture), camera);
  const Pose wMc = poseAt({0.0, 0.0, 1.1}, 0, 0, 0);  // desired orientation, further up: all corners visible
  const RenderedFrame frame = renderer.render(wMc);
  // Desired orientation: texel (0, 0) = world (+0.30, +0.40) shows at the image's top-left.
  const std::array<std::pair<Eigen::Vector2d, cv::Vec3b>, 4> expected = {
      {{{75, 75}, {0, 0, 255}}, {{1425, 75}, {0, 255, 0}}, {{1425, 1050}, {255, 0, 0}}, {{75, 1050}, {0, 0, 0}}}};
  for (const auto& [texel, colour] : expected) {
    const Eigen::Vector2d px =
        camera.project(wMc.inverse() * posterPointFromTexel(renderer.scene(), texel.x(), texel.y()));
    const auto at = frame.image.at<cv::Vec3b>(static_cast<int>(px.y()), static_cast<int>(px.x()));
    EXPECT_LT(cv::norm(cv::Vec3d(at) - cv::Vec3d(colour)), 3.0)
        << "texel " << texel.transpose() << " at " << px.transpose();
  }
  const Eigen::Vector2d tl = camera.project(wMc.inverse() * Eigen::Vector3d(0.30, 0.40, 0.01));
  EXPECT_LT(tl.x(), camera.cx);
  EXPECT_LT(tl.y(), camera.cy);
}

TEST(Renderer, AgreesWithVispImageSimulatorAndAMirroredMappingDoesNot) {
#ifndef ARTVS_HAVE_VISP
  GTEST_SKIP() << "built without ViSP (libvisp-dev): no vpImageSimulator reference";
#else
  const CameraIntrinsics camera = simulationCamera();
  const PosterScene scene = loadPosterScene();
  const Pose wMc = poseAt({0.03, -0.05, 0.36}, 7, -5, 12);  // unminified: ~1.5 image px per texel
  const int cols = scene.texture.cols, rows = scene.texture.rows;

  // ViSP maps its corner X[0] to texel centre (0, 0) and X[2] to (rows - 1, cols - 1): give it texel centres.
  vpColVector corners[4];
  const std::array<Eigen::Vector2d, 4> texel_centres = {
      {{0.5, 0.5}, {cols - 0.5, 0.5}, {cols - 0.5, rows - 0.5}, {0.5, rows - 0.5}}};
  for (size_t i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = posterPointFromTexel(scene, texel_centres[i].x(), texel_centres[i].y());
    corners[i].resize(3);
    for (unsigned k = 0; k < 3; ++k) corners[i][k] = p[k];
  }
  vpImage<vpRGBa> texture(static_cast<unsigned>(rows), static_cast<unsigned>(cols));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const auto bgr = scene.texture.at<cv::Vec3b>(r, c);
      texture[static_cast<unsigned>(r)][static_cast<unsigned>(c)] = vpRGBa(bgr[2], bgr[1], bgr[0], 255);
    }
  vpImageSimulator simulator(vpImageSimulator::COLORED);
  simulator.setInterpolationType(vpImageSimulator::BILINEAR_INTERPOLATION);
  simulator.init(texture, corners);
  const Eigen::Matrix4d cMw = wMc.inverse().matrix();
  vpHomogeneousMatrix cMo;
  for (unsigned r = 0; r < 4; ++r)
    for (unsigned c = 0; c < 4; ++c) cMo[r][c] = cMw(r, c);
  simulator.setCameraPosition(cMo);
  vpImage<vpRGBa> visp_image(static_cast<unsigned>(camera.height), static_cast<unsigned>(camera.width),
                             vpRGBa(0, 0, 0, 0));
  simulator.getImage(visp_image, vpCameraParameters(camera.fx, camera.fy, camera.cx, camera.cy));

  cv::Mat reference(camera.height, camera.width, CV_8UC3), written(camera.height, camera.width, CV_8U);
  for (int r = 0; r < camera.height; ++r)
    for (int c = 0; c < camera.width; ++c) {
      const vpRGBa& p = visp_image[static_cast<unsigned>(r)][static_cast<unsigned>(c)];
      reference.at<cv::Vec3b>(r, c) = cv::Vec3b(p.B, p.G, p.R);
      written.at<uchar>(r, c) = p.A == 255 ? 255 : 0;
    }
  // The poster area: where ViSP drew, less a 3 px margin at its edges.
  cv::Mat mask;
  cv::erode(written, mask, cv::Mat::ones(7, 7, CV_8U));
  ASSERT_GT(cv::countNonZero(mask), camera.width * camera.height / 2);

  const RenderedFrame ours = Renderer(scene, camera).render(wMc);
  const double agreement = psnr(ours.image, reference, mask);
  EXPECT_GE(agreement, 25.0);

  cv::Mat mirrored;
  cv::flip(scene.texture, mirrored, 1);
  PosterScene mirrored_scene = scene;
  mirrored_scene.texture = mirrored;
  const double mirrored_psnr = psnr(Renderer(mirrored_scene, camera).render(wMc).image, reference, mask);
  cv::Mat shifted;  // the texture moved by 4 texels (~6 image px)
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 4, 0, 1, 0);
  cv::warpAffine(scene.texture, shifted, shift, scene.texture.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  PosterScene shifted_scene = scene;
  shifted_scene.texture = shifted;
  const double shifted_psnr = psnr(Renderer(shifted_scene, camera).render(wMc).image, reference, mask);
  EXPECT_LT(mirrored_psnr, 18.0);
  EXPECT_LT(shifted_psnr, agreement - 5.0);
  RecordProperty("psnr_db", std::to_string(agreement));
  std::cout << "PSNR vs vpImageSimulator: " << agreement << " dB; mirrored " << mirrored_psnr << " dB; shifted "
            << shifted_psnr << " dB\n";
#endif
}

TEST(Renderer, DepthAtDesiredPoseIsTheHeightAbovePoster) {
  const RenderedFrame frame = Renderer(loadPosterScene(), simulationCamera()).render(desiredCameraPose());
  ASSERT_EQ(frame.depth.type(), CV_32F);
  ASSERT_EQ(frame.image.type(), CV_8UC3);
  ASSERT_EQ(frame.depth.size(), cv::Size(1440, 1080));
  EXPECT_NEAR(frame.depth.at<float>(540, 720), 0.60f, 1e-6);
  // Fronto-parallel: the poster overfills the image, so every pixel sees it at 0.60 m.
  double lo, hi;
  cv::minMaxLoc(frame.depth, &lo, &hi);
  EXPECT_NEAR(lo, 0.60, 1e-6);
  EXPECT_NEAR(hi, 0.60, 1e-6);
}

TEST(Renderer, DepthBackProjectsOntoTheRightPlane) {
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(loadPosterScene(), camera);
  const auto poses = sampleInitialPoses();
  for (size_t index : {size_t{0}, size_t{137}, size_t{499}}) {
    const Pose& wMc = poses[index].wMc;
    const RenderedFrame frame = renderer.render(wMc);
    int on_poster = 0, on_ground = 0;
    for (int v = 5; v < camera.height; v += 97)
      for (int u = 3; u < camera.width; u += 89) {
        const float z = frame.depth.at<float>(v, u);
        ASSERT_TRUE(std::isfinite(z) && z > 0) << "pose " << index << " pixel " << u << "," << v;
        const Eigen::Vector2d n = camera.normalise({u, v});
        const Eigen::Vector3d world = wMc * (static_cast<double>(z) * Eigen::Vector3d(n.x(), n.y(), 1.0));
        const bool inside = std::abs(world.x()) <= 0.30 + 1e-4 && std::abs(world.y()) <= 0.40 + 1e-4;
        if (std::abs(world.z() - 0.01) < 1e-5 && inside) {
          ++on_poster;
        } else {
          EXPECT_NEAR(world.z(), 0.0, 1e-5) << "pose " << index << " pixel " << u << "," << v;
          EXPECT_FALSE(std::abs(world.x()) < 0.29 && std::abs(world.y()) < 0.39) << "ground depth inside the poster";
          if (std::abs(world.x()) > 0.31 || std::abs(world.y()) > 0.41) {  // clear of the blended edge
            EXPECT_EQ(frame.image.at<cv::Vec3b>(v, u), cv::Vec3b(128, 128, 128));
          }
          ++on_ground;
        }
      }
    EXPECT_GT(on_poster, 0);
    EXPECT_GT(on_ground, 0) << "pose " << index << " should show some ground";
  }
}

TEST(Renderer, RaysAboveTheHorizonHaveNanDepthAndGroundColour) {
  // A camera just above the poster looking at the horizon: the upper half of the image sees no ground, and its
  // rays meet the poster plane BEHIND the camera, which a bare homography would texture.
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(loadPosterScene(), camera);
  Pose wMc = Pose::Identity();
  Eigen::Matrix3d wRc;  // optical z along world +x (horizontal), x along world -y, y down (-z)
  wRc.col(0) = Eigen::Vector3d(0, -1, 0);
  wRc.col(1) = Eigen::Vector3d(0, 0, -1);
  wRc.col(2) = Eigen::Vector3d(1, 0, 0);
  wMc.linear() = wRc;
  wMc.translation() = Eigen::Vector3d(0.0, 0.0, 0.05);
  const RenderedFrame frame = renderer.render(wMc);
  int nan_pixels = 0, finite_pixels = 0;
  for (int v = 0; v < camera.height; v += 7)
    for (int u = 0; u < camera.width; u += 7) {
      const float z = frame.depth.at<float>(v, u);
      if (std::isnan(z)) {
        ++nan_pixels;
        EXPECT_LT(v, camera.cy + 1);
        ASSERT_EQ(frame.image.at<cv::Vec3b>(v, u), cv::Vec3b(128, 128, 128)) << u << "," << v;
      } else {
        ++finite_pixels;
        EXPECT_GT(z, 0);
        EXPECT_GT(v, camera.cy - 1);
      }
    }
  EXPECT_GT(nan_pixels, 1000);
  EXPECT_GT(finite_pixels, 1000);
}

TEST(Renderer, MipmapsFilterAFineCheckerboardSeenFromFar) {
  // One-texel checkerboard: aliasing would show as strong high-contrast patterns; a matching mip level gives
  // the average grey.
  cv::Mat texture(1125, 1500, CV_8UC3);
  for (int r = 0; r < texture.rows; ++r)
    for (int c = 0; c < texture.cols; ++c) texture.at<cv::Vec3b>(r, c) = cv::Vec3b::all((r + c) % 2 ? 255 : 0);
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(sceneWith(texture), camera);
  EXPECT_GE(renderer.mipLevels(), 5);
  for (const Pose& wMc : {poseAt({0, 0, 3.0}, 0, 0, 10), poseAt({0.1, 0.2, 2.0}, 8, -6, 40)}) {
    const RenderedFrame frame = renderer.render(wMc);
    // The central poster area (well inside its edges).
    cv::Mat grey;
    cv::cvtColor(frame.image, grey, cv::COLOR_BGR2GRAY);
    const Eigen::Vector2d centre = camera.project(wMc.inverse() * Eigen::Vector3d(0, 0, 0.01));
    const cv::Rect box(static_cast<int>(centre.x()) - 60, static_cast<int>(centre.y()) - 60, 120, 120);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey(box), mean, stddev);
    EXPECT_NEAR(mean[0], 127.5, 10);
    EXPECT_LT(stddev[0], 25) << "aliasing: the checkerboard was not filtered";
  }
}

TEST(Renderer, ReusedBuffersGiveTheSameFrame) {
  const Renderer renderer(loadPosterScene(), simulationCamera());
  const auto poses = sampleInitialPoses();
  RenderedFrame reused;
  renderer.render(poses[3].wMc, reused);
  renderer.render(poses[7].wMc, reused);
  const RenderedFrame fresh = renderer.render(poses[7].wMc);
  EXPECT_EQ(cv::norm(reused.image, fresh.image, cv::NORM_INF), 0.0);
  cv::Mat a = reused.depth.clone(), b = fresh.depth.clone();
  cv::patchNaNs(a, -1);
  cv::patchNaNs(b, -1);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(Renderer, BadInputIsAnError) {
  EXPECT_THROW(Renderer(PosterScene{}, simulationCamera()), Error);
  EXPECT_THROW(Renderer(sceneWith(cv::Mat(30, 40, CV_8UC1, cv::Scalar(1))), simulationCamera()), Error);
  EXPECT_THROW(Renderer(sceneWith(cv::Mat(30, 40, CV_8UC3)), CameraIntrinsics{}), Error);
}
