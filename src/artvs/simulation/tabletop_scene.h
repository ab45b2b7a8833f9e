#pragma once
// 3D tabletop scenes for the grasping trials (issue 42; the paper's grasping table): a target object of a category
// among distractors, on a table of one of the paper's four backgrounds, rendered by MeshRenderer.
//
// Categories and their instances (instance 0 is the category's reference, 1-5 its test instances; each instance is
// the same object whatever the scene's seed, so instance-level trials move one object and category-level trials
// swap it for another):
//   bottle  surfaces of revolution lying on the table: body radius 28-40 mm, 180-260 mm long, a shoulder and a
//           neck of their own, a label cut from Debian's Klimt painting on a glass colour; instance 5 is nearly
//           textureless and glossy (one dark colour, a strong highlight under the light).
//   box     boxes with real relief and sharp edges (the brief accepts boxes if argued: their grasp is across the
//           short side, like a shoe's across its width, and their faces give features at every scale); 140-220 x
//           50-75 x 40-80 mm, every face printed with a crop of the same painting.
// Backgrounds are procedural, from the scene's seed: plain wood (grain), aluminium foil (crumpled facets, high
// contrast), crumpled kraft paper (brown, creases), a textured kitchen towel (a woven check).
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/simulation/grasp_geometry.h"
#include "artvs/simulation/mesh.h"
#include "artvs/simulation/mesh_renderer.h"

namespace artvs {

enum class ObjectCategory { Bottle, Box };
enum class TableBackground { Wood, Foil, Kraft, Towel };
std::string categoryName(ObjectCategory c);
std::string backgroundName(TableBackground b);
ObjectCategory parseCategory(const std::string& name);     // bottle | box; Error otherwise
TableBackground parseBackground(const std::string& name);  // wood | foil | kraft | towel; Error otherwise

struct TabletopObject {
  TexturedMesh mesh;
  GraspObject grasp;  // the primitive its grasp is judged on; it bounds the mesh
  ObjectCategory category = ObjectCategory::Bottle;
  int instance = 0;
};

struct TabletopScene {
  TexturedMesh table;                   // object_id 1
  std::vector<TabletopObject> objects;  // object i has object_id i + 2
  int target = 0;
  double table_z = 0;
  TableBackground background = TableBackground::Wood;
  MeshLighting lighting;  // on, from above and to the side
};

struct TabletopParams {
  ObjectCategory category = ObjectCategory::Bottle;
  int instance = 0;  // the target's
  TableBackground background = TableBackground::Wood;
  int distractors = 4;          // of both categories, other instances than the target's
  double spread = 0.22;         // distractor centres within +- this (m) of the table centre
  double target_spread = 0.03;  // the target's centre within +- this
  double min_gap = 0.02;        // between objects' footprint circles
  std::string label_image = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";
};

// One instance of a category, its footprint centred on wMo's origin (on the table plane, z up). Error for an
// instance outside 0-5 or an unreadable label image.
TabletopObject makeTabletopObject(ObjectCategory category, int instance, const Pose& wMo, const cv::Mat& label_source);
// The table's texture for a background, deterministic from the seed.
cv::Mat tableTexture(TableBackground background, uint64_t seed, cv::Size size = {2048, 1536});
// A scene from a seed: the target near the table centre with a random yaw, distractors around it without overlap.
TabletopScene makeTabletopScene(uint64_t seed, const TabletopParams& params = {});
// The same scene with every distractor placed anew (the target and table unchanged), for moved-clutter trials.
TabletopScene moveDistractors(const TabletopScene& scene, uint64_t seed, const TabletopParams& params = {});
// The scene of a grasp trial: the target replaced by `instance` of its category (the reference itself for
// instance-level trials), its place moved by up to `shift` metres and its yaw by up to `yaw_deg`, without touching a
// distractor (up to 100 draws, else it stays where the reference was).
TabletopScene withTestObject(const TabletopScene& scene, int instance, uint64_t seed, double shift, double yaw_deg,
                             const TabletopParams& params = {});
// The light of a trial: the scene's with its intensity scaled by 0.85-1.15 and its direction turned by up to 15
// degrees, from the seed (mild lighting variation between the desired view and the trial).
MeshLighting varyLighting(const MeshLighting& lighting, uint64_t seed);
// The meshes to render: the table, then the objects.
std::vector<TexturedMesh> sceneMeshes(const TabletopScene& scene);

}  // namespace artvs
