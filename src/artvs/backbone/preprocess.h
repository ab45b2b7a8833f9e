#pragma once
// Image preprocessing shared by every ViT backbone: 8-bit BGR -> antialiased resize -> RGB in [0, 1] -> the model's
// mean/std (ImageNet for DINO, CLIP for C-RADIOv3), as planar float32 (channel, row, column).
#include <array>
#include <vector>

#include <opencv2/core.hpp>

namespace artvs {

struct ImageTensor {
  int height = 0, width = 0;
  std::vector<float> chw;  // [3, height, width], R, G, B planes
};

// `bgr` is CV_8UC3 in OpenCV channel order, any size. Resized to `input` (width x height) with the project's
// antialiased resize (core/image_resize.h); not resized when it already has that size. A pure function.
// mean, std: per RGB channel, applied to values in [0, 1]; ImageNet's unless given.
using ChannelStats = std::array<float, 3>;
inline constexpr ChannelStats kImagenetMean = {0.485f, 0.456f, 0.406f}, kImagenetStd = {0.229f, 0.224f, 0.225f};
ImageTensor preprocessImage(const cv::Mat& bgr, cv::Size input, const ChannelStats& mean = kImagenetMean,
                            const ChannelStats& std = kImagenetStd);

}  // namespace artvs
