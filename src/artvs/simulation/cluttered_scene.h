#pragma once
// Cluttered scenes for the ROI mode (issue 26): several textured planar objects lying flat at different heights and
// places on a textured ground, one of them the target and the others distractors of the same kind. The renderer
// gives colour, depth and the exact visible mask and box of every object in every frame. Objects are horizontal
// planes seen from above, so drawing them from the lowest to the highest occludes correctly in colour and depth.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/core/types.h"
#include "artvs/simulation/renderer.h"

namespace artvs {

struct SceneObject {
  cv::Mat texture;  // 8-bit BGR; columns along the object's own x axis
  cv::Rect crop;    // where the texture was cut from the object image
  double width_m = 0.16, height_m = 0.12;
  Eigen::Vector2d centre{0, 0};  // world x, y
  double yaw = 0;                // radians: the object's x axis from world x towards world y
  double z = 0.02;               // height of its plane
};

struct ClutteredScene {
  cv::Mat ground_texture;                              // 8-bit BGR, centred on the world origin
  double ground_width_m = 2.0, ground_height_m = 1.5;  // along world y (texture columns) and world x (rows)
  cv::Scalar outside_bgr{128, 128, 128};               // the ground beyond its texture
  std::vector<SceneObject> objects;
  int target = 0;  // index of the target among the objects
};

struct ClutterParams {
  int objects = 5;                                   // the target and objects - 1 distractors
  double object_width = 0.16, object_height = 0.12;  // metres
  double spread_x = 0.16, spread_y = 0.22;           // objects' centres within +- these (world x, y)
  double target_spread = 0.06;                       // the target's centre within +- this of the origin
  double min_z = 0.02, max_z = 0.10;  // plane heights: the target's is max_z, the distractors' below max_z - 0.01
  // Servo trials: the current frames see the distractors rearranged (rearrangeDistractors) while the desired view
  // saw them where makeClutteredScene put them; false: one rigid scene for both.
  bool moved_distractors = false;
  // The objects' textures are crops of this image (the Solvay photograph: faces among faces), the ground is the
  // other; both from Debian's visp-images-data, never a benchmark poster.
  std::string object_image =
      "/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png";
  std::string ground_image = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";
};

// A random scene from a seed: object places, yaws, heights and texture crops. Unreadable images are an Error.
ClutteredScene makeClutteredScene(uint64_t seed, const ClutterParams& params = {});

// The same scene with every distractor at a new random place, yaw and height drawn as makeClutteredScene draws them
// (textures, target and ground unchanged): the table after the clutter was moved, the target still where the
// desired view saw it.
ClutteredScene rearrangeDistractors(const ClutteredScene& scene, uint64_t seed, const ClutterParams& params = {});

struct ClutteredFrame {
  cv::Mat image;                   // CV_8UC3
  cv::Mat depth;                   // CV_32F metres along the optical axis, NaN above the horizon
  cv::Mat labels;                  // CV_8U: 0 ground, i + 1 object i (what each pixel shows)
  std::vector<cv::Rect2d> boxes;   // per object: the bounding box of its visible pixels; empty when hidden
  std::vector<double> visible;     // per object: visible pixels / pixels of its unoccluded projection
  cv::Mat mask(int object) const;  // 8-bit 255 on object's visible pixels
};

class ClutteredRenderer : public FrameRenderer {
 public:
  ClutteredRenderer(ClutteredScene scene, const CameraIntrinsics& camera);
  ClutteredFrame render(const Pose& wMc) const;
  void render(const Pose& wMc, RenderedFrame& frame) const override;  // colour and depth only
  const ClutteredScene& scene() const { return scene_; }
  const CameraIntrinsics& camera() const override { return camera_; }

 private:
  void draw(const Pose& wMc, ClutteredFrame& out, bool ground_truth) const;

  struct Plane {
    std::vector<cv::Mat> mips;                   // texture pyramid (INTER_AREA halvings)
    std::vector<cv::Mat> coverage;               // per level, all 255 (the warp of it is the plane's footprint)
    Eigen::Vector3d origin, axis_col, axis_row;  // world: texel (0, 0) corner and one texel along cols and rows
  };
  ClutteredScene scene_;
  CameraIntrinsics camera_;
  Plane ground_;
  std::vector<Plane> objects_;   // in scene order
  std::vector<int> draw_order_;  // lowest plane first
};

}  // namespace artvs
