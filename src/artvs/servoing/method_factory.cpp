#include "artvs/servoing/method_factory.h"

#include <algorithm>

#include "artvs/core/error.h"
#include "artvs/engine/machine_precision.h"
#include "artvs/servoing/classical_method.h"

namespace artvs {

const std::vector<std::string>& builtinMethodNames() {
  static const std::vector<std::string> names = {"sift", "orb", "akaze", "vitvs", "artvs"};
  return names;
}

bool isVitMethod(const std::string& name) { return name == "vitvs" || name == "artvs"; }
bool isClassicalMethod(const std::string& name) { return name == "sift" || name == "orb" || name == "akaze"; }

bool defaultRobustControl(const std::string& method, const std::string& backbone) {
  return method == "artvs" && isBuiltinBackbone(backbone);
}

RobustResidual defaultRobustResidual(const std::string& method, const std::string& backbone) {
  return method == "artvs" && isBuiltinBackbone(backbone) ? RobustResidual::Model : RobustResidual::Error;
}

int defaultCoarseFallbackSize(const std::string& method, const std::string& backbone) {
  return method == "artvs" && isBuiltinBackbone(backbone) ? 512 : 0;
}

void applyMethodDefaults(MethodConfig& config, const std::string& alignment) {
  applyAlignmentPreset(alignment.empty() ? defaultAlignmentPreset(config.backbone) : alignment, config.vit);
  // The built-in backbone's tiled matches are refined to subpixel (README, results).
  config.vit.refine_matches = isBuiltinBackbone(config.backbone);
  config.vit.coarse_fallback_size = defaultCoarseFallbackSize(config.method, config.backbone);
}

std::string tiledBackboneFor(const MethodConfig& config) {
  if (!config.tiled_backbone.empty()) return config.tiled_backbone;
  return config.backbone == "builtin" ? "builtin-centred" : config.backbone;
}

bool usesVitEngine(const MethodConfig& config) {
  if (!isVitMethod(config.method)) return false;
  return !isBuiltinBackbone(config.backbone) ||
         (config.method == "artvs" && !isBuiltinBackbone(tiledBackboneFor(config)));
}

Precision defaultPrecision(const MethodConfig& config) {
  const bool all_checkpoints = isVitMethod(config.method) && !isBuiltinBackbone(config.backbone) &&
                               (config.method != "artvs" || !isBuiltinBackbone(tiledBackboneFor(config)));
  return all_checkpoints ? machinePrecision() : Precision::F32;
}

void validate(const MethodConfig& config, const MethodMakers& extra) {
  const auto& builtin = builtinMethodNames();
  if (std::find(builtin.begin(), builtin.end(), config.method) == builtin.end() && !extra.count(config.method)) {
    std::string known;
    for (const auto& n : builtin) known += (known.empty() ? "" : ", ") + n;
    for (const auto& [n, maker] : extra) known += ", " + n;
    throw Error("unknown method '" + config.method + "' (expected " + known + ")");
  }
  validate(config.vit);
  if (config.classical.matches < 4) throw Error("matches (K) must be at least 4");
  if (!(config.classical.ratio > 0 && config.classical.ratio <= 1)) throw Error("ratio must lie in (0, 1]");
  if (!config.tiled_backbone.empty() && config.method != "artvs") throw Error("tiled_backbone applies to artvs only");
  if (config.vit.phase != Phase::Coarse && config.method != "artvs") throw Error("phase tiled applies to artvs only");
  if (config.backbone_options.threads < 0) throw Error("threads must be >= 0 (0: all cores)");
}

MethodFactory::MethodFactory(const MethodConfig& config, MethodMakers extra)
    : config_(config), extra_(std::move(extra)) {
  validate(config_, extra_);
  if (!isVitMethod(config_.method)) return;
  backbone_ = openBackbone(config_.backbone, config_.backbone_options);
  if (config_.method == "artvs") {
    const std::string tiled = tiledBackboneFor(config_);
    if (tiled != config_.backbone) tiled_backbone_ = openBackbone(tiled, config_.backbone_options);
  }
}

std::unique_ptr<ServoMethod> MethodFactory::make() const {
  if (const auto it = extra_.find(config_.method); it != extra_.end()) return it->second(config_);
  if (isClassicalMethod(config_.method))
    return std::make_unique<ClassicalMethod>(classicalKindFromName(config_.method), config_.classical);
  if (config_.method == "vitvs") return std::make_unique<VitVsMethod>(backbone_, config_.vit);
  return std::make_unique<ArtVsMethod>(backbone_, config_.vit, tiled_backbone_);
}

std::unique_ptr<ServoMethod> makeMethod(const MethodConfig& config) { return MethodFactory(config).make(); }

}  // namespace artvs
