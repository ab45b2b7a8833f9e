#include "artvs/backbone/preprocess.h"

#include "artvs/core/error.h"
#include "artvs/core/image_resize.h"

namespace artvs {

ImageTensor preprocessImage(const cv::Mat& bgr, cv::Size input, const ChannelStats& mean, const ChannelStats& std) {
  if (bgr.empty()) throw Error("preprocessImage: empty image");
  if (bgr.type() != CV_8UC3) throw Error("preprocessImage: expected an 8-bit 3-channel BGR image (CV_8UC3)");
  if (input.width <= 0 || input.height <= 0) throw Error("preprocessImage: input size must be positive");
  const cv::Mat resized = resizeAntialiased(bgr, input);
  ImageTensor t;
  t.height = input.height;
  t.width = input.width;
  const size_t plane = static_cast<size_t>(t.height) * t.width;
  t.chw.resize(3 * plane);
  for (int y = 0; y < t.height; ++y) {
    const uint8_t* row = resized.ptr<uint8_t>(y);
    for (int x = 0; x < t.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const int bgr_channel = 2 - c;  // OpenCV stores B, G, R
        const float value = static_cast<float>(row[3 * x + bgr_channel]) / 255.0f;
        t.chw[static_cast<size_t>(c) * plane + static_cast<size_t>(y) * t.width + x] = (value - mean[c]) / std[c];
      }
  }
  return t;
}

}  // namespace artvs
