#pragma once
// When a servo run ends without ground truth (SIMULATION.md "Ending a trial and judging it", the rules a live robot
// can apply too): the feature error or the command settles, or the matches keep failing. The simulator adds the
// ground-truth rules (pose settled, divergence) on top; a live node uses these alone.
#include <optional>
#include <string>

#include "artvs/core/types.h"

namespace artvs {

struct StopRules {
  int early_stop_after = 300;         // settling is only checked from this many iterations on
  int pixel_settled_iterations = 10;  // mean feature error <= pixel_settled_px for this many iterations
  double pixel_settled_px = 0.5;
  int velocity_settled_iterations = 100;  // every command component below velocity_settled for this many
  double velocity_settled = 1e-4;
  int max_consecutive_failures = 10;  // iterations without enough matches in a row -> "no_matches"
};

class ConvergenceMonitor {
 public:
  explicit ConvergenceMonitor(const StopRules& rules = {}) : rules_(rules) {}
  // An iteration's control outcome; true when failures in a row reached the limit (the run ends: "no_matches").
  bool tooManyFailures(bool valid) {
    failures_ = valid ? 0 : failures_ + 1;
    return failures_ >= rules_.max_consecutive_failures;
  }
  // After iteration `iterations_done` (1-based count): "converged_pixels" or "velocity_settled" once settled.
  std::optional<std::string> settled(int iterations_done, bool valid, double mean_px, const Twist& command) {
    pixel_ = (valid && mean_px <= rules_.pixel_settled_px) ? pixel_ + 1 : 0;
    velocity_ = (valid && command.cwiseAbs().maxCoeff() < rules_.velocity_settled) ? velocity_ + 1 : 0;
    if (iterations_done < rules_.early_stop_after) return std::nullopt;
    if (pixel_ >= rules_.pixel_settled_iterations) return "converged_pixels";
    if (velocity_ >= rules_.velocity_settled_iterations) return "velocity_settled";
    return std::nullopt;
  }
  void reset() { failures_ = pixel_ = velocity_ = 0; }
  const StopRules& rules() const { return rules_; }

 private:
  StopRules rules_;
  int failures_ = 0, pixel_ = 0, velocity_ = 0;
};

}  // namespace artvs
