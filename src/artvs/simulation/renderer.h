#pragma once
// Renders the poster scene from a camera pose: per-pixel ray/plane intersection with mipmapped bilinear texture
// sampling (so that distant posters do not alias), RGB8 plus float32 depth (metres along the optical axis).
// Rays that miss the ground (above the horizon) are drawn in the ground colour with NaN depth.
#include <opencv2/core.hpp>
#include <vector>

#include "artvs/simulation/scene.h"

namespace artvs {

struct RenderedFrame {
  cv::Mat image;  // CV_8UC3 BGR
  cv::Mat depth;  // CV_32F metres; NaN where the ray misses the ground
  cv::Mat mask;   // CV_16U object ids, 0 where nothing is hit (MeshRenderer); empty for the planar renderers
};

// Mip pyramid of an 8-bit texture by exact box halvings, level 0 the texture itself, built once per texture.
std::vector<cv::Mat> buildMipmaps(const cv::Mat& texture);
// The mip level for `texels_per_pixel` texels of level 0 per image pixel (the longer screen derivative of the
// texture coordinate: the OpenGL rule), in [0, level_count).
int levelForMinification(double texels_per_pixel, int level_count);

// What a simulated trial renders its frames with: the poster scene (Renderer) or a cluttered scene
// (cluttered_scene.h).
class FrameRenderer {
 public:
  virtual ~FrameRenderer() = default;
  // Renders into `frame`'s buffers (reused from call to call).
  virtual void render(const Pose& wMc, RenderedFrame& frame) const = 0;
  virtual const CameraIntrinsics& camera() const = 0;
};

class Renderer : public FrameRenderer {
 public:
  // Builds the texture's mipmap pyramid once; `scene.texture` may be a perturbed copy (one renderer per texture).
  Renderer(const PosterScene& scene, const CameraIntrinsics& camera);
  RenderedFrame render(const Pose& wMc) const;
  // Same, reusing the buffers of `frame` (no per-frame allocation in a servo loop).
  void render(const Pose& wMc, RenderedFrame& frame) const override;
  // Number of mipmap levels (level 0 is the texture itself).
  int mipLevels() const { return static_cast<int>(mipmaps_.size()); }
  const CameraIntrinsics& camera() const override { return camera_; }
  const PosterScene& scene() const { return scene_; }

 private:
  PosterScene scene_;
  CameraIntrinsics camera_;
  std::vector<cv::Mat> mipmaps_;
};

}  // namespace artvs
