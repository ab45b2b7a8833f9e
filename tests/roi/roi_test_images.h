#pragma once
// Synthetic textures for the detector tests: deterministic, rich in corners and blobs at several scales, and free
// of any benchmark image.
#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace artvs::test {

inline cv::Mat randomTexture(cv::Size size, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat image(size, CV_8UC3);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, {0, 0}, 4);
  cv::normalize(image, image, 0, 255, cv::NORM_MINMAX);
  for (int i = 0; i < 300; ++i) {
    const cv::Point p(rng.uniform(0, size.width), rng.uniform(0, size.height));
    const cv::Scalar colour(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256));
    const int r = rng.uniform(3, 30);
    if (i % 2) cv::circle(image, p, r, colour, cv::FILLED, cv::LINE_AA);
    else cv::rectangle(image, {p.x - r, p.y - r / 2, 2 * r, r}, colour, cv::FILLED);
  }
  cv::GaussianBlur(image, image, {0, 0}, 0.8);
  return image;
}

}  // namespace artvs::test
