#pragma once
// A smooth random 8-bit texture (blurred uniform noise, stretched to 0-255): gradients at every scale, which point
// tracking needs. Deterministic from the seed.
#include <opencv2/imgproc.hpp>

#include "artvs/core/random.h"

namespace artvs::testing {

inline cv::Mat randomTexture(cv::Size size, uint64_t seed) {
  cv::Mat noise(size, CV_32F), out;
  Rng rng(seed);
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c) noise.at<float>(r, c) = static_cast<float>(rng.uniform01());
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  noise.convertTo(out, CV_8U);
  return out;
}

}  // namespace artvs::testing
