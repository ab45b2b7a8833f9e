#pragma once
// The interface every servoing method implements (oracle, classical, ViT-VS, ART-VS): given the desired frame once
// and the current frame each iteration, produce correspondences in original-image pixels. The control law
// (ibvs.h) is independent of where the correspondences come from.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"
#include "artvs/core/types.h"

namespace artvs {

// One camera frame: 8-bit BGR image and float32 depth in metres (Z along the optical axis; 0 or NaN = invalid).
struct Frame {
  Frame() = default;
  Frame(cv::Mat image_bgr, cv::Mat depth_m, std::optional<Pose> wMc = std::nullopt)
      : image(std::move(image_bgr)), depth(std::move(depth_m)), ground_truth_wMc(std::move(wMc)) {}

  cv::Mat image;
  cv::Mat depth;
  std::optional<Pose> ground_truth_wMc;  // set by the simulator only; used by the oracle method
  // The intrinsics the image was taken with, where known: the depth-rectified alignment (align_rectify) needs them.
  std::optional<CameraIntrinsics> camera;
  // ROI mode (METHOD.md section 7; methods whose params say roi). The desired frame: the target's box from the target
  // source, and optionally its mask (8-bit, the image's size; none: the box is the target). A current frame: the box
  // the tracker follows (roi_tracking.h). Full-image pixels.
  std::optional<cv::Rect2d> roi;
  cv::Mat roi_mask;
};

enum class Phase { Coarse = 0, Tiled = 1 };

struct MethodStep {
  Correspondences matches;
  Phase phase = Phase::Coarse;
  int candidates = 0;            // matches found before sampling (best buddies, cross-checked matches)
  double detect_s = 0;           // time in the backbone or feature detector
  double match_s = 0;            // time in matching and sampling
  bool coarse_fallback = false;  // ART-VS: this coarse step ran at the fallback input (coarse_fallback_size)
  int tiles = 0;                 // ART-VS tiled phase: tiles encoded in this step (all of them unless scheduled)
  int tiles_total = 0;           // ART-VS tiled phase: tiles in the grid

  // The share of the grid's tiles this step encoded (1 outside a scheduled tiled pass).
  double tileShare() const { return tiles_total > 0 ? static_cast<double>(tiles) / tiles_total : 1.0; }
};

const char* phaseName(Phase phase);  // "coarse", "tiled"

// One candidate angle of in-plane rotation alignment and its score.
struct RotationCandidate {
  double angle = 0;   // degrees the current image was rotated by (from image x towards image y)
  double score = -1;  // -1 when the angle gave no best buddy
  int buddies = 0;
  double refined = 0;         // refinement on: the angle plus its similarity fit's rotation (the angle when none fits)
  double refined_score = -1;  // rescoring on: the score at `refined` (-1: not scored again)
};

// What rotation alignment chose (METHOD.md section 4): rotate the current image by `angle` degrees about its centre
// (from image x towards image y) to make it look most like the desired image; the camera then rolls by -angle
// about its optical axis.
struct RotationAlignment {
  double angle = 0;       // in [0, 360): the best candidate's angle, plus the refinement when refinement is on
  double spacing = 90;    // between neighbouring candidates; a choice within half of it of the truth is right
  double refinement = 0;  // degrees added to the best candidate by the refinement
  std::vector<RotationCandidate> candidates;  // in angle order
  // align_rectify: the current view's tilt (degrees) that was undone before scoring; -1: the view was not rectified
  // (option off, or no usable depth, intrinsics or plane in either view).
  double rectified_tilt = -1;
};

// What a method is, for logs, records and user interfaces (no casts to the concrete type needed).
struct MethodDescription {
  std::string name;                    // "artvs", "orb", ...
  std::vector<std::string> backbones;  // ViT methods: the single-pass backbone, then (ART-VS) the tiles' backbone
  Phase phase = Phase::Coarse;         // the phase the next match() runs in (single-pass methods: coarse)
};

class ServoMethod {
 public:
  virtual ~ServoMethod() = default;
  virtual std::string name() const = 0;
  virtual MethodDescription describe() const { return {name(), {}, Phase::Coarse}; }
  // Called once per run with the desired (goal) frame; resets all per-run state. Every random draw of the run
  // (correspondence sampling) comes from a generator seeded with `seed`.
  virtual void setDesired(const Frame& desired, uint64_t seed) = 0;
  // In-plane rotation alignment (METHOD.md section 4): the angle a (the paper: one of 0, 90, 180, 270 degrees) by
  // which the current image must be rotated (about its centre, measured from image x towards image y) to look most
  // like the desired image; the caller then rolls the camera by -a about its optical axis. nullopt: the method
  // skips this step.
  virtual std::optional<RotationAlignment> alignRotation(const Frame& /*current*/) { return std::nullopt; }
  // Correspondences for one servo iteration.
  virtual MethodStep match(const Frame& current) = 0;
  // Bytes of scratch memory the method keeps between iterations (its backbones' included).
  virtual size_t workspaceBytes() const { return 0; }
};

}  // namespace artvs
