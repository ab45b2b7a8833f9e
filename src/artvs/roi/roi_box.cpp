#include "artvs/roi/roi_box.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {
namespace {

std::string describe(const cv::Rect2d& box) {
  std::ostringstream out;
  out << "[" << box.x << ", " << box.y << ", " << box.width << ", " << box.height << "]";
  return out.str();
}

}  // namespace

cv::Rect2d clipBox(const cv::Rect2d& box, cv::Size image) {
  if (!std::isfinite(box.x) || !std::isfinite(box.y) || !std::isfinite(box.width) || !std::isfinite(box.height))
    throw Error("ROI box " + describe(box) + " is not finite");
  if (box.width <= 0 || box.height <= 0) throw Error("ROI box " + describe(box) + " is empty");
  const cv::Rect2d clipped = box & cv::Rect2d(0, 0, image.width, image.height);
  if (clipped.width < 1 || clipped.height < 1)
    throw Error("ROI box " + describe(box) + " has no pixel inside the " + std::to_string(image.width) + " x " +
                std::to_string(image.height) + " image");
  return clipped;
}

cv::Rect2d padBox(const cv::Rect2d& box, double fraction, cv::Size image) {
  const cv::Rect2d b = clipBox(box, image);
  const double dx = fraction * b.width, dy = fraction * b.height;
  return clipBox({b.x - dx, b.y - dy, b.width + 2 * dx, b.height + 2 * dy}, image);
}

cv::Rect pixelRect(const cv::Rect2d& box, cv::Size image) {
  const cv::Rect2d b = clipBox(box, image);
  const int x0 = std::clamp(static_cast<int>(std::floor(b.x)), 0, image.width - 1);
  const int y0 = std::clamp(static_cast<int>(std::floor(b.y)), 0, image.height - 1);
  const int x1 = std::clamp(static_cast<int>(std::ceil(b.x + b.width)), x0 + 1, image.width);
  const int y1 = std::clamp(static_cast<int>(std::ceil(b.y + b.height)), y0 + 1, image.height);
  return {x0, y0, x1 - x0, y1 - y0};
}

void checkMask(const cv::Mat& mask, cv::Size image) {
  if (mask.empty()) throw Error("ROI mask is empty");
  if (mask.type() != CV_8UC1)
    throw Error("ROI mask must be 8-bit single-channel (got type " + std::to_string(mask.type()) + ")");
  if (mask.size() != image)
    throw Error("ROI mask is " + std::to_string(mask.cols) + " x " + std::to_string(mask.rows) + ", the image " +
                std::to_string(image.width) + " x " + std::to_string(image.height));
}

cv::Rect2d maskBox(const cv::Mat& mask) {
  if (mask.empty() || mask.type() != CV_8UC1) throw Error("ROI mask must be a non-empty 8-bit single-channel image");
  const cv::Rect r = cv::boundingRect(mask);
  if (r.area() == 0) throw Error("ROI mask has no target pixel");
  return cv::Rect2d(r);
}

double boxIou(const cv::Rect2d& a, const cv::Rect2d& b) {
  if (a.area() <= 0 || b.area() <= 0) return 0;
  const double inter = (a & b).area();
  return inter / (a.area() + b.area() - inter);
}

double boxDice(const cv::Rect2d& a, const cv::Rect2d& b) {
  if (a.area() <= 0 || b.area() <= 0) return 0;
  return 2 * (a & b).area() / (a.area() + b.area());
}

RoiGrid roiGrid(cv::Size2d roi, int tile_size, int matches, int max_side) {
  if (tile_size <= 0 || matches <= 0 || max_side < 1)
    throw Error("roiGrid: tile size, K and the side limit must be positive");
  if (!(roi.width > 0) || !(roi.height > 0)) throw Error("roiGrid: the ROI is empty");
  RoiGrid grid;
  grid.cols = std::clamp(static_cast<int>(std::ceil(roi.width / tile_size)), 1, max_side);
  grid.rows = std::clamp(static_cast<int>(std::ceil(roi.height / tile_size)), 1, max_side);
  grid.per_tile = std::max(1, matches / (grid.cols * grid.rows));
  return grid;
}

std::vector<bool> patchMask(const cv::Mat& mask, const cv::Rect2d& box, int cols, int rows, double min_fraction) {
  if (mask.empty() || mask.type() != CV_8UC1) throw Error("patchMask: the mask must be 8-bit single-channel");
  if (cols <= 0 || rows <= 0) throw Error("patchMask: the grid is empty");
  const cv::Rect r = pixelRect(box, mask.size());
  // Area-averaging the crop to one value per patch gives each patch's fraction of target pixels.
  cv::Mat binary = (mask(r) > 0) / 255, fraction;
  binary.convertTo(binary, CV_32F);
  cv::resize(binary, fraction, {cols, rows}, 0, 0, cv::INTER_AREA);
  std::vector<bool> keep(static_cast<size_t>(cols) * rows);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) keep[static_cast<size_t>(y) * cols + x] = fraction.at<float>(y, x) >= min_fraction;
  return keep;
}

cv::Point2d cropToImage(const cv::Point2d& p, const cv::Rect2d& box, cv::Size input) {
  return {box.x + p.x * (box.width / input.width), box.y + p.y * (box.height / input.height)};
}

}  // namespace artvs
