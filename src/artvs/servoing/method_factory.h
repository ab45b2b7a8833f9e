#pragma once
// The one seam that builds a servoing method from its configuration, for the CLI, the simulator, the bindings and
// user code alike: ViT methods (vitvs, artvs) with their backbones and classical ones (sift, orb, akaze). No scene
// is needed; a method that needs more than its configuration (the simulator's oracle needs the scene and camera) is
// added by the layer that has those, as a named maker.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "artvs/backbone/backbone.h"
#include "artvs/features/classical_matcher.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/servo_method.h"
#include "artvs/servoing/vit_methods.h"

namespace artvs {

// Every field is named as its preset key (configs/*.yaml, `artvs sim --KEY`); the key `matches` sets vit.matches
// and classical.matches, the method uses its own.
struct MethodConfig {
  std::string method = "artvs";      // sift | orb | akaze | vitvs | artvs (or a registered name, e.g. oracle)
  std::string backbone = "builtin";  // ViT methods: builtin, builtin-centred or a checkpoint folder
  std::string tiled_backbone;        // artvs: the tiled phase's backbone (empty: tiledBackboneFor's default)
  BackboneOptions backbone_options;  // precision, pos_interp, threads
  VitMethodParams vit;               // vitvs, artvs
  ClassicalParams classical;         // sift, orb, akaze
};

// The methods the factory builds by itself.
const std::vector<std::string>& builtinMethodNames();
bool isVitMethod(const std::string& name);
bool isClassicalMethod(const std::string& name);
// ART-VS's tiled-phase backbone: `tiled_backbone` when set, else `backbone`, except that the built-in backbone's
// tiles default to "builtin-centred": its plain histograms make noise patches of perturbed views match each other
// (cosine ~1), the centred ones do not, and as the coarse backbone the centred variant diverges (README, results).
std::string tiledBackboneFor(const MethodConfig& config);
// The IBVS law the settings layer (presets, CLI, ROS) applies when `robust_control` is not named: the robust law
// (Tukey weights) for ART-VS on the built-in backbones, where it wins on the development poster (README, results);
// the paper's plain law for ViT-VS (its patch-centre matches give zero errors short of the goal, and the robust law,
// following their majority, stops there), ViT checkpoints and the classical methods.
bool defaultRobustControl(const std::string& method, const std::string& backbone);
// What the robust law's weights come from when `robust_residual` is not named: the interaction model's residual for
// ART-VS on the built-in backbones (on the development poster it ends the false equilibria that the error norms
// settle in 44-55 cm from the goal; README, results), the error norms (ViSP's) elsewhere.
RobustResidual defaultRobustResidual(const std::string& method, const std::string& backbone);
// ART-VS's coarse fallback (VitMethodParams::coarse_fallback_size) when the key is not named: 512 for ART-VS on the
// built-in backbones, where it wins on the development poster (README, results); 0 (off, the paper) elsewhere.
int defaultCoarseFallbackSize(const std::string& method, const std::string& backbone);
// Whether the method runs the ViT engine (a ViT method with a checkpoint backbone): only then does precision matter.
bool usesVitEngine(const MethodConfig& config);
// The precision the settings layer (presets, `artvs sim`, `artvs servo`) applies when `precision` is not named: the
// machine's (machinePrecision) when every backbone of the method is a checkpoint, f32 otherwise (the built-in
// backbone computes in f32 only and refuses bf16).
Precision defaultPrecision(const MethodConfig& config);
// The settings layer's method defaults for config.method on config.backbone, in one place for `artvs sim`, presets,
// Python, ROS and `artvs servo`: the alignment preset `alignment` (empty: defaultAlignmentPreset), refined tiled
// matches on the built-in backbones and defaultCoarseFallbackSize. Named keys are applied after it.
void applyMethodDefaults(MethodConfig& config, const std::string& alignment = "");

// Builds a method from a configuration; `extra` names its own methods.
using MethodMaker = std::function<std::unique_ptr<ServoMethod>(const MethodConfig&)>;
using MethodMakers = std::map<std::string, MethodMaker>;

// The one set of checks of a configuration (without loading anything); an Error naming the key.
void validate(const MethodConfig& config, const MethodMakers& extra = {});

// Loads (once) what a method needs, then builds fresh method objects from it, e.g. one per trial.
class MethodFactory {
 public:
  explicit MethodFactory(const MethodConfig& config, MethodMakers extra = {});
  std::unique_ptr<ServoMethod> make() const;
  const MethodConfig& config() const { return config_; }
  // The loaded backbones (ViT methods), or null.
  std::shared_ptr<Backbone> backbone() const { return backbone_; }
  std::shared_ptr<Backbone> tiledBackbone() const { return tiled_backbone_ ? tiled_backbone_ : backbone_; }

 private:
  MethodConfig config_;
  MethodMakers extra_;
  std::shared_ptr<Backbone> backbone_, tiled_backbone_;
};

// One method, loading its backbones: MethodFactory(config).make().
std::unique_ptr<ServoMethod> makeMethod(const MethodConfig& config);

}  // namespace artvs
