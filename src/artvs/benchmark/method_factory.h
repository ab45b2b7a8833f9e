#pragma once
// Builds servoing methods by name for the benchmark and the CLI: oracle, sift, orb, akaze, vitvs, artvs.
#include <memory>
#include <string>

#include "artvs/engine/backbone.h"
#include "artvs/features/classical_matcher.h"
#include "artvs/servoing/servo_method.h"
#include "artvs/simulation/scene.h"

namespace artvs {

struct MethodConfig {
  std::string name = "oracle";       // oracle | sift | orb | akaze | vitvs | artvs
  std::string backbone = "builtin";  // ViT methods: "builtin" or a checkpoint folder
  std::string tiled_backbone;        // ART-VS: the tiled phase's backbone (empty: tiledBackboneFor's default)
  BackboneOptions backbone_options;
  int max_matches = 24;                   // K
  int align_matches = 48;                 // K for rotation alignment
  double tau = 0.20;                      // ART-VS phase switch
  int grid = 0;                           // ART-VS tile grid n (0: from the image size)
  int input_width = 0, input_height = 0;  // ViT-VS single-pass input (0: backbone native size)
  bool binning = true;
  bool align_all_buddies = false;  // rotation score over all best buddies instead of the K selected
};

bool isVitMethod(const std::string& name);
// ART-VS's tiled-phase backbone: `tiled_backbone` when set, else `backbone`, except that the built-in backbone's
// tiles default to "builtin-centred": its plain histograms make noise patches of perturbed views match each other
// (cosine ~1), the centred ones do not, and as the coarse backbone the centred variant diverges (README, results).
std::string tiledBackboneFor(const MethodConfig& config);
bool isKnownMethod(const std::string& name);

// Loads (once) what a method needs and builds fresh method objects from it, one per trial.
class MethodFactory {
 public:
  explicit MethodFactory(const MethodConfig& config);
  // A new method for one trial; `scene` and `camera` serve the oracle.
  std::unique_ptr<ServoMethod> make(const PosterScene& scene, const CameraIntrinsics& camera) const;
  const MethodConfig& config() const { return config_; }
  // The loaded backbone (ViT methods), or null.
  std::shared_ptr<Backbone> backbone() const { return backbone_; }

 private:
  MethodConfig config_;
  std::shared_ptr<Backbone> backbone_, tiled_backbone_;
};

}  // namespace artvs
