#pragma once
// In-plane rotation alignment (paper section "Initialization", METHOD.md section 4): ViT descriptors are not
// rotation invariant, so the current image is rotated virtually by 0, 90, 180 and 270 degrees, each rotation is
// matched against the desired image with a coarse single pass, and the best-scoring angle is returned.
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/core/feature_grid.h"
#include "artvs/core/random.h"
#include "artvs/features/dense_descriptors.h"

namespace artvs {

enum class AlignmentScore {
  SelectedPairs,   // mean cosine of the K sampled best buddies (the reference)
  AllBestBuddies,  // mean cosine over every best buddy (lower variance)
};

// The image rotated by `angle_deg` (a multiple of 90) about its centre, same size, uncovered area white. The angle
// is measured from image x towards image y, i.e. clockwise on screen (servo_method.h convention).
cv::Mat rotateImage(const cv::Mat& image, int angle_deg);

struct RotationAlignmentParams {
  cv::Size input;  // single-pass network input (the desired grid's input size)
  int k = 48;      // pairs sampled per angle
  Binning binning = Binning::LogHierarchy1;
  AlignmentScore score = AlignmentScore::SelectedPairs;
};

struct RotationCandidate {
  int angle = 0;
  double score = 0;  // -1 when the angle gave no best buddy
  int buddies = 0;
};

struct RotationAlignment {
  int angle = 0;                              // the best candidate's angle (the lowest angle among equal scores)
  std::vector<RotationCandidate> candidates;  // 0, 90, 180, 270
};

// Scores the four rotations of `current` against `desired` (features of the desired image at params.input). The
// four rotated images go through the backbone in one batch.
RotationAlignment alignRotation(Backbone& backbone, const FeatureGrid& desired, const cv::Mat& current,
                                const RotationAlignmentParams& params, Rng& rng);

}  // namespace artvs
