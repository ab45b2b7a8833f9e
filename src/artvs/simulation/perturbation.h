#pragma once
// The per-trial appearance perturbation of the poster texture (SIMULATION.md "Perturbation"): random erasing,
// colour jitter, additive Gaussian noise, then 8-bit conversion with wrap-around (reference) or clipping.
#include <opencv2/core.hpp>

#include "artvs/core/random.h"

namespace artvs {

enum class Overflow { Wrap, Clip };

struct PerturbationParams {
  double erase_probability = 0.5;
  double erase_area_min = 0.02, erase_area_max = 0.33;
  double erase_ratio_min = 0.3, erase_ratio_max = 3.3;  // log-uniform aspect ratio
  double brightness = 0.6;                              // factor U[1 - b, 1 + b]
  double contrast = 0.4;                                // factor U[1 - c, 1 + c]
  double noise_sigma = 0.05;                            // on [0, 1]
  Overflow overflow = Overflow::Wrap;
};

// What was drawn, for traces and tests.
struct PerturbationDraw {
  bool erased = false;
  cv::Rect erase_rect;
  double brightness_factor = 1, contrast_factor = 1;
  bool brightness_first = true;
  uint64_t noise_seed = 0;  // seed of the per-block noise streams (drawn from the trial's Rng)
};

// Returns a perturbed copy of an 8-bit BGR texture (the input is left unchanged); all draws come from rng (the
// Gaussian noise from streams seeded by one draw of it). An empty or non-CV_8UC3 texture is an Error.
cv::Mat perturbTexture(const cv::Mat& texture, Rng& rng, const PerturbationParams& params = {},
                       PerturbationDraw* draw = nullptr);

}  // namespace artvs
