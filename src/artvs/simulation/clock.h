#pragma once
// How simulated time advances per servo iteration (SIMULATION.md "Time"): a fixed step (default 1/15 s), the
// measured compute time of the iteration (the wall-clock behaviour of the Gazebo reference), or 1/F for a given F.
#include <string>

namespace artvs {

struct SimClock {
  enum class Mode { Fixed, Wall, Fps };
  Mode mode = Mode::Fixed;
  double fps = 15.0;  // Fixed uses 15, Fps uses the given rate

  // Parses "fixed", "wall" or "fps:F" (F > 0); Error otherwise.
  static SimClock parse(const std::string& text);
  std::string toString() const;
  // Seconds of simulated motion for an iteration that took compute_s to compute.
  double step(double compute_s) const { return mode == Mode::Wall ? compute_s : 1.0 / fps; }
};

}  // namespace artvs
