#include "artvs/simulation/scene.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "artvs/core/error.h"

namespace artvs {

CameraIntrinsics simulationCamera() {
  // SIMULATION.md "Camera": HFOV 65 deg over 1440 px.
  CameraIntrinsics camera;
  camera.fx = camera.fy = 720.0 / std::tan(32.5 * M_PI / 180.0);
  camera.cx = 720.0;
  camera.cy = 540.0;
  camera.width = 1440;
  camera.height = 1080;
  return camera;
}

Pose desiredCameraPose() {
  // Columns of wRc are the optical axes in world coordinates: x along world -y, y along world -x, z down.
  Eigen::Matrix3d wRc;
  wRc << 0, -1, 0,  //
      -1, 0, 0,     //
      0, 0, -1;
  Pose wMc = Pose::Identity();
  wMc.linear() = wRc;
  wMc.translation() = Eigen::Vector3d(0.0, 0.0, 0.61);
  return wMc;
}

std::string defaultPosterPath() {
  return "/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png";
}

PosterScene loadPosterScene(const std::string& path) {
  const std::string file = path.empty() ? defaultPosterPath() : path;
  const cv::Mat image = cv::imread(file, cv::IMREAD_COLOR);
  if (image.empty()) throw Error("cannot read poster image '" + file + "' (missing, unreadable or empty)");
  // Largest centred crop with an exact 4:3 aspect, so that texels are square on the 0.80 x 0.60 m poster.
  const int unit = std::min(image.cols / 4, image.rows / 3);
  if (unit < 1) throw Error("poster image '" + file + "' is too small to crop to 4:3");
  const cv::Rect crop((image.cols - 4 * unit) / 2, (image.rows - 3 * unit) / 2, 4 * unit, 3 * unit);
  PosterScene scene;
  scene.texture = image(crop).clone();
  return scene;
}

Eigen::Vector3d posterPointFromTexel(const PosterScene& scene, double col, double row) {
  // Texel (0, 0)'s outer corner sits at world (+height/2, +width/2); columns run along -y, rows along -x.
  const double x = 0.5 * scene.height_m - row * scene.height_m / scene.texture.rows;
  const double y = 0.5 * scene.width_m - col * scene.width_m / scene.texture.cols;
  return {x, y, scene.poster_z};
}

}  // namespace artvs
