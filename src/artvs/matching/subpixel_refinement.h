#pragma once
// OURS, an option of ART-VS's tiled phase (`refine_matches`): a best buddy pairs two patch centres, so near the goal
// every pair joins a patch with its own grid cell and the pixel error is zero while the camera is still up to half a
// tile patch off (about 0.8 cm at the benchmark's distance): the servo stops there. Moving each current point to
// where the desired image's window around the desired point correlates best (normalised cross-correlation, so
// brightness and contrast changes do not matter), to a fraction of a pixel, turns that dead zone into a measured
// error the control law can drive to zero.
#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"

namespace artvs {

struct MatchRefinementParams {
  int half_window = 12;  // template (2 h + 1)^2 around the desired point, original-image pixels
  int search_px = 16;    // the current point moves at most this far in x and in y
  double min_ncc = 0.6;  // below: the pair is dropped (the windows do not look alike: a wrong best buddy)
};

// Refined copies of `matches` (same order, dropped ones left out). Pairs whose template or search window leaves its
// image keep their points unrefined. Both images 8-bit BGR; an Error otherwise.
Correspondences refineMatches(const cv::Mat& desired, const cv::Mat& current, const Correspondences& matches,
                              const MatchRefinementParams& params = {});

}  // namespace artvs
