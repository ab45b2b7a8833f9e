#pragma once
// Image preprocessing shared by every ViT backbone: 8-bit BGR -> antialiased resize -> RGB in [0, 1] -> ImageNet
// mean/std, as planar float32 (channel, row, column).
#include <vector>

#include <opencv2/core.hpp>

namespace artvs {

struct ImageTensor {
  int height = 0, width = 0;
  std::vector<float> chw;  // [3, height, width], R, G, B planes
};

// `bgr` is CV_8UC3 in OpenCV channel order, any size. Resized to `input` (width x height) with cv::INTER_AREA when
// shrinking and cv::INTER_CUBIC when enlarging; not resized when it already has that size. A pure function.
ImageTensor preprocessImage(const cv::Mat& bgr, cv::Size input);

}  // namespace artvs
