// The texture perturbation chain (SIMULATION.md "Perturbation"): each stage's statistics over many draws.
#include <gtest/gtest.h>

#include <cmath>

#include "artvs/core/error.h"
#include "artvs/simulation/perturbation.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

// Only the stages a test looks at: the others set to the identity.
PerturbationParams onlyErasing() {
  PerturbationParams p;
  p.brightness = p.contrast = p.noise_sigma = 0;
  return p;
}

PerturbationParams onlyNoise(Overflow overflow) {
  PerturbationParams p;
  p.erase_probability = 0;
  p.brightness = p.contrast = 0;
  p.overflow = overflow;
  return p;
}

double fractionOf(const cv::Mat& image, int lo, int hi) {
  cv::Mat in;
  cv::inRange(image.reshape(1), lo, hi, in);
  return static_cast<double>(cv::countNonZero(in)) / static_cast<double>(image.total() * image.channels());
}

}  // namespace

TEST(Perturbation, ReturnsACopyAndLeavesTheInputUnchanged) {
  const cv::Mat texture = loadPosterScene().texture;
  const cv::Mat before = texture.clone();
  Rng rng(11);
  const cv::Mat out = perturbTexture(texture, rng);
  EXPECT_EQ(cv::norm(texture, before, cv::NORM_INF), 0.0);
  EXPECT_NE(out.data, texture.data);
  EXPECT_EQ(out.size(), texture.size());
  EXPECT_EQ(out.type(), CV_8UC3);
  EXPECT_GT(cv::norm(out, texture, cv::NORM_L1) / static_cast<double>(texture.total()), 10.0);
}

TEST(Perturbation, SameSeedSameTextureOtherSeedOtherTexture) {
  const cv::Mat texture(150, 200, CV_8UC3, cv::Scalar(90, 120, 150));
  Rng a(5), b(5), c(6);
  const cv::Mat x = perturbTexture(texture, a), y = perturbTexture(texture, b), z = perturbTexture(texture, c);
  EXPECT_EQ(cv::norm(x, y, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(x, z, cv::NORM_INF), 0.0);
}

TEST(Perturbation, ErasingRateAreaAndAspectMatchTheirParameters) {
  const cv::Mat texture(150, 200, CV_8UC3, cv::Scalar::all(200));
  const PerturbationParams params = onlyErasing();
  Rng rng(21);
  const int draws = 2000;
  int erased = 0;
  double area_min = 1, area_max = 0, ratio_min = 100, ratio_max = 0;
  for (int i = 0; i < draws; ++i) {
    PerturbationDraw draw;
    const cv::Mat out = perturbTexture(texture, rng, params, &draw);
    if (!draw.erased) {
      EXPECT_EQ(cv::norm(out, texture, cv::NORM_INF), 0.0);
      continue;
    }
    ++erased;
    const cv::Rect& r = draw.erase_rect;
    ASSERT_TRUE((r & cv::Rect(0, 0, texture.cols, texture.rows)) == r) << "rectangle outside the texture";
    const double area = static_cast<double>(r.area()) / static_cast<double>(texture.total());
    area_min = std::min(area_min, area);
    area_max = std::max(area_max, area);
    ratio_min = std::min(ratio_min, static_cast<double>(r.height) / r.width);
    ratio_max = std::max(ratio_max, static_cast<double>(r.height) / r.width);
    // Filled with 0 (black), everything else untouched (jitter and noise are off here).
    EXPECT_EQ(cv::countNonZero(out(r).reshape(1)), 0);
    EXPECT_EQ(cv::countNonZero(out.reshape(1)), static_cast<int>(texture.total() * 3 - r.area() * 3));
  }
  EXPECT_NEAR(static_cast<double>(erased) / draws, 0.5, 0.04);
  // Area fraction U[0.02, 0.33] up to the rounding of h and w (about 1% on a 200 x 150 texture).
  EXPECT_GT(area_min, 0.02 - 0.01);
  EXPECT_LT(area_min, 0.03);
  EXPECT_LT(area_max, 0.33 + 0.01);
  EXPECT_GT(area_max, 0.30);
  // Aspect ratio h / w log-uniform in [0.3, 3.3] (large ones only fit when the area is small).
  EXPECT_GT(ratio_min, 0.3 * 0.9);
  EXPECT_LT(ratio_min, 0.4);
  EXPECT_LT(ratio_max, 3.3 * 1.1);
  EXPECT_GT(ratio_max, 2.5);
}

TEST(Perturbation, JitterFactorsAndOrderMatchTheirParameters) {
  const cv::Mat texture(30, 40, CV_8UC3, cv::Scalar::all(100));
  Rng rng(31);
  const int draws = 4000;
  double b_min = 10, b_max = 0, b_sum = 0, c_min = 10, c_max = 0, c_sum = 0;
  int brightness_first = 0;
  for (int i = 0; i < draws; ++i) {
    PerturbationDraw d;
    perturbTexture(texture, rng, {}, &d);
    b_min = std::min(b_min, d.brightness_factor);
    b_max = std::max(b_max, d.brightness_factor);
    c_min = std::min(c_min, d.contrast_factor);
    c_max = std::max(c_max, d.contrast_factor);
    b_sum += d.brightness_factor;
    c_sum += d.contrast_factor;
    brightness_first += d.brightness_first ? 1 : 0;
  }
  EXPECT_GE(b_min, 0.4);
  EXPECT_LT(b_min, 0.42);
  EXPECT_LE(b_max, 1.6);
  EXPECT_GT(b_max, 1.58);
  EXPECT_NEAR(b_sum / draws, 1.0, 0.02);  // sd of the mean: 0.35 / sqrt(4000) = 0.0055
  EXPECT_GE(c_min, 0.6);
  EXPECT_LT(c_min, 0.61);
  EXPECT_LE(c_max, 1.4);
  EXPECT_GT(c_max, 1.39);
  EXPECT_NEAR(c_sum / draws, 1.0, 0.012);
  EXPECT_NEAR(static_cast<double>(brightness_first) / draws, 0.5, 0.03);
}

TEST(Perturbation, BrightnessScalesAndContrastBlendsWithTheMeanGrey) {
  // Two grey levels, no erasing and no noise: the output follows the drawn factors exactly (up to truncation).
  cv::Mat texture(40, 40, CV_8UC3, cv::Scalar::all(50));
  texture.rowRange(20, 40).setTo(cv::Scalar::all(150));
  PerturbationParams params;
  params.erase_probability = 0;
  params.noise_sigma = 0;
  Rng rng(41);
  for (int i = 0; i < 50; ++i) {
    PerturbationDraw d;
    const cv::Mat out = perturbTexture(texture, rng, params, &d);
    const double b = d.brightness_factor, c = d.contrast_factor;
    auto expected = [&](double x) {
      auto clamp01 = [](double y) { return std::clamp(y, 0.0, 1.0); };
      if (d.brightness_first) {
        const double mean = (clamp01(b * 50 / 255) + clamp01(b * 150 / 255)) / 2;  // luma weights sum to 1
        return 255 * clamp01(c * clamp01(b * x / 255) + (1 - c) * mean);
      }
      const double mean = 100.0 / 255;
      return 255 * clamp01(b * clamp01(c * x / 255 + (1 - c) * mean));
    };
    EXPECT_NEAR(out.at<cv::Vec3b>(5, 5)[1], expected(50), 1.0) << "b " << b << " c " << c;
    EXPECT_NEAR(out.at<cv::Vec3b>(35, 5)[2], expected(150), 1.0) << "b " << b << " c " << c;
  }
}

TEST(Perturbation, ContrastUsesLumaOfTheRightChannels) {
  // Pure blue (BGR 255, 0, 0) has luma 0.114: contrast 1.4 pulls the zero channels to max(0, -0.4 * 0.114 * ...)
  // = 0 and the blue one to 1.4 - 0.4 * 0.114 (clamped to 1); with red the mean is 0.299. Compare a texture half
  // blue, half black: mean luma = 0.057 if B is read as blue, 0.1495 if channels were swapped.
  cv::Mat texture(20, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  texture.rowRange(0, 10).setTo(cv::Scalar(255, 0, 0));
  PerturbationParams params;
  params.erase_probability = 0;
  params.noise_sigma = 0;
  params.brightness = 0;
  Rng rng(51);
  for (int i = 0; i < 20; ++i) {
    PerturbationDraw d;
    const cv::Mat out = perturbTexture(texture, rng, params, &d);
    const double c = d.contrast_factor;
    if (c > 0.9) continue;  // below 1 the black half rises to (1 - c) mean
    const double expected = 255 * (1 - c) * 0.5 * 0.114;
    EXPECT_NEAR(out.at<cv::Vec3b>(15, 3)[0], expected, 1.0) << "c " << c;
  }
}

TEST(Perturbation, NoiseHasTheRequestedStandardDeviation) {
  const cv::Mat texture(300, 400, CV_8UC3, cv::Scalar::all(128));
  Rng rng(61);
  const cv::Mat out = perturbTexture(texture, rng, onlyNoise(Overflow::Clip));
  cv::Scalar mean, stddev;
  cv::meanStdDev(out.reshape(1), mean, stddev);
  // N(0, 0.05) x 255 = 12.75 grey levels; the cast truncates (mean 127.5, +1/12 variance).
  EXPECT_NEAR(stddev[0], std::sqrt(12.75 * 12.75 + 1.0 / 12), 0.1);
  EXPECT_NEAR(mean[0], 127.5, 0.15);
  // Independent per channel: the channels of a pixel are uncorrelated.
  std::vector<cv::Mat> ch;
  cv::split(out, ch);
  cv::Mat b, g;
  ch[0].convertTo(b, CV_64F, 1, -mean[0]);
  ch[1].convertTo(g, CV_64F, 1, -mean[0]);
  EXPECT_LT(std::abs(cv::mean(b.mul(g))[0]) / (stddev[0] * stddev[0]), 0.02);
}

TEST(Perturbation, WrapWrapsSaturatedValuesAndClipClips) {
  const cv::Mat white(200, 200, CV_8UC3, cv::Scalar::all(255)), black(200, 200, CV_8UC3, cv::Scalar::all(0));
  Rng r1(71), r2(71), r3(72), r4(72);
  const cv::Mat white_wrap = perturbTexture(white, r1, onlyNoise(Overflow::Wrap));
  const cv::Mat white_clip = perturbTexture(white, r2, onlyNoise(Overflow::Clip));
  const cv::Mat black_wrap = perturbTexture(black, r3, onlyNoise(Overflow::Wrap));
  const cv::Mat black_clip = perturbTexture(black, r4, onlyNoise(Overflow::Clip));
  // 255 n is N(0, 12.75); the cast truncates toward zero, so [255, 256) stays 255 and (-1, 0] stays 0:
  // P(255 n >= 1) = P(255 n <= -1) = 1 - Phi(1 / 12.75) = 0.4687.
  const double beyond_one = 0.5 * std::erfc(1.0 / 12.75 / std::sqrt(2.0));
  // White + noise: values of 256 and more wrap to 0 .. ~60, or stay 255 when clipped.
  EXPECT_NEAR(fractionOf(white_wrap, 0, 80), beyond_one, 0.01);
  EXPECT_NEAR(fractionOf(white_clip, 255, 255), 0.5, 0.01);
  EXPECT_EQ(fractionOf(white_clip, 0, 150), 0.0);
  // Black + noise: values of -1 and less wrap to 255, 254, ..., or stay 0 when clipped.
  EXPECT_NEAR(fractionOf(black_wrap, 180, 255), beyond_one, 0.01);
  EXPECT_EQ(fractionOf(black_clip, 100, 255), 0.0);
  EXPECT_NEAR(fractionOf(black_clip, 0, 0), 1.0 - beyond_one, 0.01);
  // The same draws: wrap and clip agree exactly where nothing overflowed.
  cv::Mat agree;
  cv::compare(white_wrap, white_clip, agree, cv::CMP_EQ);
  EXPECT_NEAR(static_cast<double>(cv::countNonZero(agree.reshape(1))) / static_cast<double>(white.total() * 3),
              1.0 - beyond_one, 0.01);
}

TEST(Perturbation, BadInputIsAnError) {
  Rng rng(1);
  EXPECT_THROW(perturbTexture(cv::Mat(), rng), Error);
  EXPECT_THROW(perturbTexture(cv::Mat(10, 10, CV_8UC1, cv::Scalar(3)), rng), Error);
}
