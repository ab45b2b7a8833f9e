#include "artvs/benchmark/method_factory.h"

#include "artvs/core/error.h"
#include "artvs/servoing/classical_method.h"
#include "artvs/servoing/vit_methods.h"
#include "artvs/simulation/oracle_method.h"

namespace artvs {

bool isVitMethod(const std::string& name) { return name == "vitvs" || name == "artvs"; }

std::string tiledBackboneFor(const MethodConfig& config) {
  if (!config.tiled_backbone.empty()) return config.tiled_backbone;
  return config.backbone == "builtin" ? "builtin-centred" : config.backbone;
}

bool isKnownMethod(const std::string& name) {
  return name == "oracle" || name == "sift" || name == "orb" || name == "akaze" || isVitMethod(name);
}

MethodFactory::MethodFactory(const MethodConfig& config) : config_(config) {
  if (!isKnownMethod(config.name))
    throw Error("unknown method '" + config.name + "' (expected oracle, sift, orb, akaze, vitvs or artvs)");
  if (config.max_matches < 4) throw Error("the number of correspondences K must be at least 4");
  if (config.tau <= 0 || config.tau >= 1) throw Error("tau must lie in (0, 1)");
  if (config.grid < 0) throw Error("grid must be positive (or 0 for the formula)");
  if (isVitMethod(config.name)) backbone_ = openBackbone(config.backbone, config.backbone_options);
  if (!config.tiled_backbone.empty() && config.name != "artvs") throw Error("tiled_backbone applies to artvs only");
  if (config.name == "artvs") {
    const std::string tiled = tiledBackboneFor(config);
    if (tiled != config.backbone) tiled_backbone_ = openBackbone(tiled, config.backbone_options);
  }
}

std::unique_ptr<ServoMethod> MethodFactory::make(const PosterScene& scene, const CameraIntrinsics& camera) const {
  if (config_.name == "oracle") return std::make_unique<OracleMethod>(scene, camera, config_.max_matches);
  if (config_.name == "sift" || config_.name == "orb" || config_.name == "akaze") {
    ClassicalParams p;
    p.max_matches = config_.max_matches;
    return std::make_unique<ClassicalMethod>(classicalKindFromName(config_.name), p);
  }
  VitMethodParams p;
  p.input = {config_.input_width, config_.input_height};
  p.k = config_.max_matches;
  p.k_align = config_.align_matches;
  p.tau = config_.tau;
  p.grid = config_.grid;
  p.binning = config_.binning ? Binning::LogHierarchy1 : Binning::None;
  p.alignment_score = config_.align_all_buddies ? AlignmentScore::AllBestBuddies : AlignmentScore::SelectedPairs;
  if (config_.name == "vitvs") return std::make_unique<VitVsMethod>(backbone_, p);
  return std::make_unique<ArtVsMethod>(backbone_, p, tiled_backbone_);
}

}  // namespace artvs
