#pragma once
// The "Hollywood poster" scene of SIMULATION.md: a textured 0.80 x 0.60 m poster in the world plane z = 0.01 on a
// grey ground plane z = 0, seen by a 1440 x 1080 pinhole camera.
#include <string>

#include <opencv2/core.hpp>

#include "artvs/core/types.h"

namespace artvs {

struct PosterScene {
  cv::Mat texture;         // 8-bit BGR, 4:3; columns run along world -y, rows along world -x
  double width_m = 0.80;   // along world y (texture columns)
  double height_m = 0.60;  // along world x (texture rows)
  double poster_z = 0.01;  // poster plane height
  double ground_z = 0.0;   // ground plane height
  cv::Scalar ground_bgr{128, 128, 128};
};

// The simulated camera: 1440 x 1080, fx = fy = 720 / tan(32.5 deg), cx = 720, cy = 540.
CameraIntrinsics simulationCamera();

// The desired (goal) pose wMc of the optical frame: centre (0, 0, 0.61), looking down, image x along world -y.
Pose desiredCameraPose();

// Path of the default poster (Solvay 1927 photograph from Debian's visp-images-data).
std::string defaultPosterPath();

// Loads a poster image (any size) and centre-crops it to 4:3. An empty path means the default poster.
// Unreadable or empty images are an Error naming the path.
PosterScene loadPosterScene(const std::string& path = "");

// World coordinates of texture pixel (col, row) (pixel centres at +0.5) on the poster plane.
Eigen::Vector3d posterPointFromTexel(const PosterScene& scene, double col, double row);

}  // namespace artvs
