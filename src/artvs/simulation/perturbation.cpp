#include "artvs/simulation/perturbation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/core.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

// Rows per noise block: each block draws its Gaussian noise from its own stream, so the result does not depend on
// how many threads run the blocks.
constexpr int kNoiseBlockRows = 32;

// ITU-R 601 luma, the grey level whose mean the contrast adjustment blends with (torchvision adjust_contrast).
constexpr double kLumaR = 0.299, kLumaG = 0.587, kLumaB = 0.114;

uint64_t mixSeed(uint64_t seed, uint64_t block) {
  // splitmix64, so that neighbouring blocks get unrelated streams.
  uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (block + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// torchvision RandomErasing.get_params: up to 10 attempts to fit a rectangle of the drawn area and aspect ratio
// (h / w); when none fits, the image is left unchanged. Python's round() rounds half to even, as nearbyint does.
bool drawErasing(int rows, int cols, Rng& rng, const PerturbationParams& p, cv::Rect& rect) {
  const double area = static_cast<double>(rows) * cols;
  const double log_ratio_min = std::log(p.erase_ratio_min), log_ratio_max = std::log(p.erase_ratio_max);
  for (int attempt = 0; attempt < 10; ++attempt) {
    const double erase_area = area * rng.uniform(p.erase_area_min, p.erase_area_max);
    const double ratio = std::exp(rng.uniform(log_ratio_min, log_ratio_max));
    const int h = static_cast<int>(std::nearbyint(std::sqrt(erase_area * ratio)));
    const int w = static_cast<int>(std::nearbyint(std::sqrt(erase_area / ratio)));
    if (!(h < rows && w < cols)) continue;
    const int top = static_cast<int>(rng.below(static_cast<uint64_t>(rows - h + 1)));
    const int left = static_cast<int>(rng.below(static_cast<uint64_t>(cols - w + 1)));
    rect = cv::Rect(left, top, w, h);
    return true;
  }
  return false;
}

using ChannelHistograms = std::array<std::array<int64_t, 256>, 3>;

ChannelHistograms channelHistograms(const cv::Mat& bgr) {
  ChannelHistograms h{};
  for (int r = 0; r < bgr.rows; ++r) {
    const uchar* p = bgr.ptr<uchar>(r);
    for (int c = 0; c < bgr.cols; ++c, p += 3) {
      ++h[0][p[0]];
      ++h[1][p[1]];
      ++h[2][p[2]];
    }
  }
  return h;
}

float adjustBrightness(float x, double factor) { return std::clamp(static_cast<float>(factor) * x, 0.0f, 1.0f); }

float adjustContrast(float x, double factor, double mean_grey) {
  return std::clamp(static_cast<float>(factor * x + (1.0 - factor) * mean_grey), 0.0f, 1.0f);
}

// The 8-bit cast of the reference, value by value: `wrap` is numpy's astype(uint8) on x86 (truncate toward zero,
// then keep the low 8 bits, so -1 -> 255 and 256 -> 0); `clip` saturates first.
uchar toByte(float scaled, Overflow overflow) {
  if (overflow == Overflow::Clip) return static_cast<uchar>(std::clamp(scaled, 0.0f, 255.0f));
  const auto integral = static_cast<int64_t>(std::clamp(scaled, -1e9f, 1e9f));
  return static_cast<uchar>(integral & 0xFF);
}

}  // namespace

cv::Mat perturbTexture(const cv::Mat& texture, Rng& rng, const PerturbationParams& params, PerturbationDraw* draw) {
  if (texture.empty()) throw Error("perturbTexture: the texture is empty");
  if (texture.type() != CV_8UC3) throw Error("perturbTexture: the texture must be 8-bit BGR (CV_8UC3)");
  PerturbationDraw drawn;

  // 1. RandomErasing, filled with 0 (black). Erased bytes are 0, exactly the value 0 in [0, 1], so the later
  //    per-value steps treat them like any other black texel.
  cv::Mat erased = texture.clone();
  if (rng.uniform01() < params.erase_probability &&
      drawErasing(texture.rows, texture.cols, rng, params, drawn.erase_rect)) {
    drawn.erased = true;
    erased(drawn.erase_rect).setTo(cv::Scalar::all(0));
  }

  // 2. ColorJitter: torchvision draws a random order (brightness before contrast with probability 1/2) and the
  //    factors U[max(0, 1 - b), 1 + b] and U[max(0, 1 - c), 1 + c]; each op clamps to [0, 1].
  drawn.brightness_first = rng.below(2) == 0;
  drawn.brightness_factor = rng.uniform(std::max(0.0, 1.0 - params.brightness), 1.0 + params.brightness);
  drawn.contrast_factor = rng.uniform(std::max(0.0, 1.0 - params.contrast), 1.0 + params.contrast);
  // Both ops act value by value, except that contrast needs the mean grey level of the image it receives: the
  // per-channel byte histograms give that mean through the value map of the steps before contrast.
  const ChannelHistograms histograms = channelHistograms(erased);
  double channel_mean[3] = {0, 0, 0};  // B, G, R
  for (int v = 0; v < 256; ++v) {
    const float x = static_cast<float>(v) / 255.0f;
    const double before_contrast = drawn.brightness_first ? adjustBrightness(x, drawn.brightness_factor) : x;
    for (size_t c = 0; c < 3; ++c)
      channel_mean[c] += before_contrast * static_cast<double>(histograms[c][static_cast<size_t>(v)]);
  }
  const auto pixels = static_cast<double>(erased.total());
  const double mean_grey = (kLumaB * channel_mean[0] + kLumaG * channel_mean[1] + kLumaR * channel_mean[2]) / pixels;
  std::array<float, 256> jitter_lut{};
  for (int v = 0; v < 256; ++v) {
    const float x = static_cast<float>(v) / 255.0f;
    jitter_lut[static_cast<size_t>(v)] =
        drawn.brightness_first
            ? adjustContrast(adjustBrightness(x, drawn.brightness_factor), drawn.contrast_factor, mean_grey)
            : adjustBrightness(adjustContrast(x, drawn.contrast_factor, mean_grey), drawn.brightness_factor);
  }

  // 3. Additive Gaussian noise N(0, sigma) per pixel and channel, then x 255 and the 8-bit cast.
  drawn.noise_seed = rng.next();
  cv::Mat out(texture.size(), CV_8UC3);
  const int values_per_row = texture.cols * 3;
  const int blocks = (texture.rows + kNoiseBlockRows - 1) / kNoiseBlockRows;
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    cv::Mat noise(kNoiseBlockRows, values_per_row, CV_32F);
    for (int b = range.start; b < range.end; ++b) {
      const int r0 = b * kNoiseBlockRows, r1 = std::min(texture.rows, r0 + kNoiseBlockRows);
      cv::RNG block_rng(mixSeed(drawn.noise_seed, static_cast<uint64_t>(b)));
      block_rng.fill(noise, cv::RNG::NORMAL, 0.0, params.noise_sigma);
      for (int r = r0; r < r1; ++r) {
        const uchar* in = erased.ptr<uchar>(r);
        const float* n = noise.ptr<float>(r - r0);
        uchar* o = out.ptr<uchar>(r);
        for (int i = 0; i < values_per_row; ++i) o[i] = toByte((jitter_lut[in[i]] + n[i]) * 255.0f, params.overflow);
      }
    }
  });
  if (draw) *draw = drawn;
  return out;
}

}  // namespace artvs
