#pragma once
// In-plane rotation alignment (paper section "Initialization", METHOD.md section 4): ViT descriptors are not
// rotation invariant, so the current image is rotated virtually by candidate angles (the paper: 0, 90, 180 and 270
// degrees), each rotation is matched against the desired image with a coarse single pass, and the best-scoring
// angle is returned. OURS, options: a finer candidate spacing, a score that also asks the matches to agree on one
// similarity transform, and a continuous refinement from that transform.
#include <opencv2/core.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/core/feature_grid.h"
#include "artvs/core/random.h"
#include "artvs/features/dense_descriptors.h"
#include "artvs/servoing/servo_method.h"

namespace artvs {

enum class AlignmentScore {
  SelectedPairs,   // mean cosine of the K sampled best buddies (the reference)
  AllBestBuddies,  // mean cosine over every best buddy (lower variance)
  // Sum of the cosines of the best buddies that agree (RANSAC) on one similarity transform between the desired and
  // the rotated current image, over the desired grid's patch count. Appearance alone cannot tell a view from its
  // turned copy when the target looks alike both ways (the paper's alignment failures on near-symmetric targets);
  // the arrangement of the matches can, unless the target is symmetric in its geometry too.
  Consistent,
};

const char* alignmentScoreName(AlignmentScore score);  // "selected", "all", "consistent"

// The image rotated by `angle_deg` about its centre, same size, uncovered area white. The angle is measured from
// image x towards image y, i.e. clockwise on screen (servo_method.h convention).
cv::Mat rotateImage(const cv::Mat& image, double angle_deg);

struct RotationAlignmentParams {
  cv::Size input;  // single-pass network input (the desired grid's input size)
  int k = 48;      // pairs sampled per angle (SelectedPairs)
  Binning binning = Binning::LogHierarchy1;
  AlignmentScore score = AlignmentScore::SelectedPairs;
  double spacing_deg = 90;  // candidates 0, spacing, 2 spacing, ...; 360 must be a whole multiple of it
  // Add the rotation of the similarity fitted (RANSAC, all best buddies) to the best candidate's matches, when it is
  // smaller than the spacing: a continuous estimate instead of the nearest candidate.
  bool refine = false;
  // Refinement on: the `rescore` best candidates are scored again at their refined angles (one more backbone batch),
  // and the best of those scores and of every candidate's score at its own angle wins. A refinement from a poor
  // similarity fit can carry a right candidate past half the spacing; scored again, it loses to that candidate.
  // 0: off (the refined best candidate wins).
  int rescore = 0;
};

// Scores the rotations of `current` against `desired` (features of the desired image at params.input, taken from a
// `desired_size` image). The rotated images go through the backbone in one batch. Throws Error on a bad spacing.
RotationAlignment alignRotation(Backbone& backbone, const FeatureGrid& desired, cv::Size desired_size,
                                const cv::Mat& current, const RotationAlignmentParams& params, Rng& rng);

// The checks of the parameters that need no backbone; an Error naming the preset key.
void validate(const RotationAlignmentParams& params);

}  // namespace artvs
