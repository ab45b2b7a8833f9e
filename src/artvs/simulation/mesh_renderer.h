#pragma once
// Renders textured triangle meshes (mesh.h) from a camera pose by ray casting with Embree (Debian's libembree-dev):
// one primary ray per pixel through the simulation camera's pinhole, as the planar renderer (renderer.h) casts
// them, so that both give the same colour, depth and pixel geometry on a planar scene. Gives colour (mipmapped
// bilinear texture sampling, the level chosen by the OpenGL rule the planar renderer uses per band, here per run of
// 8 pixels),
// depth (metres along the optical axis: the ray direction has z = 1 in the camera frame, so the hit distance is the
// depth) and the mask of object ids (0 where nothing is hit, where the depth is NaN and the colour the background).
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/simulation/mesh.h"
#include "artvs/simulation/renderer.h"

namespace artvs {

// A directional light. Off by default: every mesh shows its texture or colour as it is, as the planar renderer
// draws the poster. On: albedo x (ambient + diffuse max(0, n . l)) + a Blinn-Phong highlight of the mesh's
// `specular`, all times `intensity` (what varies between the desired view and a trial).
struct MeshLighting {
  bool enabled = false;
  Eigen::Vector3d towards_light{0.3, -0.2, 1.0};  // world direction from the scene towards the light
  double ambient = 0.55, diffuse = 0.45, intensity = 1.0;
};

class MeshRenderer : public FrameRenderer {
 public:
  // Builds the ray-casting structure and the textures' mip pyramids once. Error when a mesh is invalid
  // (validateMesh), the camera or the light is not, or Embree fails.
  MeshRenderer(std::vector<TexturedMesh> meshes, const CameraIntrinsics& camera, cv::Vec3b background = {128, 128, 128},
               const MeshLighting& lighting = {});
  ~MeshRenderer() override;
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  // Colour, depth and mask (CV_16U object ids) into `frame`'s buffers, reused from call to call.
  void render(const Pose& wMc, RenderedFrame& frame) const override;
  const CameraIntrinsics& camera() const override { return camera_; }
  size_t triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CameraIntrinsics camera_;
  MeshLighting lighting_;
};

}  // namespace artvs
