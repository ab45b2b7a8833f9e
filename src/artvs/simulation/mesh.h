#pragma once
// Textured triangle meshes for the 3D scenes of the grasping trials (issue 42): objects with relief (surfaces of
// revolution such as bottles, spheres, boxes) and planar parts (a table, a poster), in world coordinates (metres).
// The parametric builders give every mesh texture coordinates, so that a label or a background texture wraps it.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/core/types.h"

namespace artvs {

struct TexturedMesh {
  std::vector<Eigen::Vector3f> vertices;   // world frame, metres
  std::vector<Eigen::Vector2f> uv;         // per vertex: texture coordinates in [0, 1] (column, row fractions)
  std::vector<Eigen::Vector3i> triangles;  // vertex indices
  // Per-vertex unit normals for smooth shading under a light (MeshLighting); empty: each triangle's own normal.
  std::vector<Eigen::Vector3f> normals;
  cv::Mat texture;      // CV_8UC3 BGR; empty: the mesh is drawn in `colour`
  bool repeat = false;  // texture coordinates outside [0, 1] wrap (a table tiled by its texture); false: clamped
  cv::Vec3b colour{128, 128, 128};
  // Under a light: the strength of its highlight (0: matte; a glossy bottle 0.5-0.8) and how tight it is.
  float specular = 0, shininess = 40;
  uint16_t object_id = 1;  // the value of its pixels in the renderer's mask (0 is reserved for nothing hit)
};

// Error when an index is outside the vertices, uv (or non-empty normals) and vertices differ in count, a coordinate is
// not finite, the texture is neither empty nor CV_8UC3, or object_id is 0.
void validateMesh(const TexturedMesh& mesh);

// The parallelogram origin, origin + u, origin + u + v, origin + v; texture columns run along u, rows along v.
TexturedMesh quadMesh(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v);

// A surface of revolution about the z axis of `wMo`: profile points (radius, height) from bottom to top, each ring
// `segments` facets around; closed by flat caps at the first and last profile point where their radius is > 0.
// Smooth normals on the side, flat ones on the caps.
// Texture columns run around (from the object's +x axis, counter-clockwise seen from +z), rows from the top of the
// profile down, over the side; the caps take the texture's first and last row.
TexturedMesh revolutionMesh(const std::vector<Eigen::Vector2d>& profile, int segments, const Pose& wMo);
// A cylinder standing on z = 0 of `wMo`: revolutionMesh of {(r, 0), (r, h)}.
TexturedMesh cylinderMesh(double radius, double height, int segments, const Pose& wMo);
// A UV sphere: `rings` latitude bands, `segments` longitude facets.
TexturedMesh sphereMesh(const Eigen::Vector3d& centre, double radius, int rings, int segments);
// A box of size (sx, sy, sz) with its bottom face centred on the origin of `wMo`; every face shows the whole texture.
TexturedMesh boxMesh(const Eigen::Vector3d& size, const Pose& wMo);

}  // namespace artvs
