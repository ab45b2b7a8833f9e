#pragma once
// Boxes and masks of the ROI mode (METHOD.md section 7, LIVE.md "ROI mode in the reference"): validation, padding,
// overlap measures, the ROI tile grid and the patch mask that suppresses the desired image's background.
#include <vector>

#include <opencv2/core.hpp>

namespace artvs {

// The box clipped to the image; an Error when it is empty, not finite, or has no pixel inside the image.
cv::Rect2d clipBox(const cv::Rect2d& box, cv::Size image);
// The box grown by `fraction` of its width and height on each side (the reference pads the goal box by 0.1),
// clipped to the image.
cv::Rect2d padBox(const cv::Rect2d& box, double fraction, cv::Size image);
// The integer pixel rectangle covering a clipped box (at least 1 x 1), for cropping.
cv::Rect pixelRect(const cv::Rect2d& box, cv::Size image);
// Bounding box of a mask's non-zero pixels; an Error when the mask is empty or not single-channel 8-bit.
cv::Rect2d maskBox(const cv::Mat& mask);
// A mask for `image`: 8-bit single channel of the image's size, else an Error naming what is wrong.
void checkMask(const cv::Mat& mask, cv::Size image);

// Intersection over union of two boxes (0 when either is empty).
double boxIou(const cv::Rect2d& a, const cv::Rect2d& b);
// Dice coefficient of two boxes: 2 |A n B| / (|A| + |B|).
double boxDice(const cv::Rect2d& a, const cv::Rect2d& b);

// The ROI tiled phase's grid (METHOD.md section 5): n_w = ceil(W_roi / S), n_h = ceil(H_roi / S), each clamped to
// [1, max_side] (the reference: 5), and the per-tile quota K_t = max(1, floor(K / (n_w n_h))).
struct RoiGrid {
  int cols = 1, rows = 1;
  int per_tile = 1;
};
RoiGrid roiGrid(cv::Size2d roi, int tile_size, int matches, int max_side = 5);

// Which patches of a cols x rows grid laid over `box` of the mask lie on the target: a patch is kept when at least
// `min_fraction` of its pixels are set. Row-major, one entry per patch.
std::vector<bool> patchMask(const cv::Mat& mask, const cv::Rect2d& box, int cols, int rows, double min_fraction = 0.5);

// A point of a crop of `box` resized to `input` mapped back to the full image: x1 + x * (w_box / input_w).
cv::Point2d cropToImage(const cv::Point2d& p, const cv::Rect2d& box, cv::Size input);

}  // namespace artvs
