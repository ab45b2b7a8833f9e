#include "artvs/core/image_resize.h"

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {

cv::Mat resizeAntialiased(const cv::Mat& image, cv::Size size) {
  if (image.empty()) throw Error("resizeAntialiased: empty image");
  if (size.width <= 0 || size.height <= 0) throw Error("resizeAntialiased: target size must be positive");
  if (image.size() == size) return image;
  const auto filter = [](int from, int to) { return to < from ? cv::INTER_AREA : cv::INTER_CUBIC; };
  // An axis that keeps its size takes the other axis's filter (cv::resize leaves it untouched either way).
  int fx = filter(image.cols, size.width), fy = filter(image.rows, size.height);
  if (image.cols == size.width) fx = fy;
  if (image.rows == size.height) fy = fx;
  cv::Mat out;
  if (fx == fy) {
    cv::resize(image, out, size, 0, 0, fx);
  } else {  // one axis shrinks, the other grows: one pass per axis so that each gets its own filter
    cv::Mat tmp;
    cv::resize(image, tmp, {size.width, image.rows}, 0, 0, fx);
    cv::resize(tmp, out, size, 0, 0, fy);
  }
  return out;
}

}  // namespace artvs
