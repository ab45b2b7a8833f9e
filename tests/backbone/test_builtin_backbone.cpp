#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/backbone/builtin_backbone.h"
#include "artvs/core/error.h"
#include "artvs/features/dense_descriptors.h"
#include "artvs/matching/best_buddies.h"

using namespace artvs;

namespace {

const char* kKlimt = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";

cv::Mat klimtOrSkip() {
  if (!std::filesystem::exists(kKlimt)) return {};
  return cv::imread(kKlimt, cv::IMREAD_COLOR);
}

// Share of best buddies between a 256 x 256 crop and the same crop moved by (dx, dy) pixels whose displacement is
// within `tolerance` pixels of the true shift (half-patch shifts leave at least 8 px per axis).
double correctShare(Backbone& b, const cv::Mat& photo, int dx, int dy, Binning binning, double tolerance) {
  const cv::Mat d = photo(cv::Rect(64, 64, 256, 256)), c = photo(cv::Rect(64 + dx, 64 + dy, 256, 256));
  const auto grids = b.extract({d, c}, {256, 256});
  const PatchMatches bb = bestBuddies(patchSimilarity(grids[0], grids[1], binning));
  const PatchGeometry g = PatchGeometry::forInput(16, 16, 256, 256, 256, 256);
  int ok = 0;
  for (const PatchMatch& m : bb)
    ok += (g.pixel(m.desired) - g.pixel(m.current) - Eigen::Vector2d(dx, dy)).norm() <= tolerance;
  return bb.empty() ? 0.0 : static_cast<double>(ok) / static_cast<double>(bb.size());
}

}  // namespace

TEST(BuiltinBackbone, GridFollowsInputSizeAndPatch16) {
  auto b = makeBuiltinBackbone();
  EXPECT_EQ(b->patchSize(), 16);
  EXPECT_EQ(b->nativeSize(), 256);
  cv::Mat img(240, 320, CV_8UC3);
  cv::randu(img, 0, 255);
  const auto grids = b->extract({img, img}, {320, 192});
  ASSERT_EQ(grids.size(), 2u);
  EXPECT_EQ(grids[0].rows, 12);
  EXPECT_EQ(grids[0].cols, 20);
  EXPECT_EQ(grids[0].dim, b->tokenDim());
  EXPECT_EQ(grids[0].data, grids[1].data);  // deterministic
  EXPECT_THROW(b->extract({img}, {300, 192}), Error);
  BuiltinBackboneParams p;
  p.colour_weight = 0.5;
  p.scales = {3.0};
  EXPECT_EQ(makeBuiltinBackbone(p)->tokenDim(), 128 + 3);
  BackboneOptions bf16;
  bf16.precision = Precision::BF16;
  EXPECT_THROW(makeBuiltinBackbone(bf16), Error);
}

TEST(BuiltinBackbone, BestBuddiesFollowATranslation) {
  const cv::Mat photo = klimtOrSkip();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  // Default (oriented gradients, windows of 4 and 8 patches): nearly every buddy right, even for half-patch shifts.
  auto b = makeBuiltinBackbone();
  EXPECT_GT(correctShare(*b, photo, 48, 32, Binning::LogHierarchy1, 1.0), 0.9);
  EXPECT_GT(correctShare(*b, photo, 40, 24, Binning::LogHierarchy1, 12.0), 0.9);
  // The SIFT variant, at its best window (2 patches), on whole-patch shifts.
  BuiltinBackboneParams sift;
  sift.kind = BuiltinDescriptor::Sift;
  sift.scales = {2.0};
  auto s = makeBuiltinBackbone(sift);
  EXPECT_GT(correctShare(*s, photo, 48, 32, Binning::LogHierarchy1, 1.0), 0.85);
}

// The fast sparse evaluation of the oriented-gradient descriptor equals the reference full-blur implementation up
// to float rounding: default scales (integer sample positions), fractional scales (bilinear reads), a non-square
// input, and a one-patch input whose blur kernel is far wider than the image (repeated border reflection).
TEST(BuiltinBackbone, FastOrientedGradientsMatchReference) {
  cv::Mat img(240, 320, CV_8UC3);
  cv::randu(img, 0, 255);
  cv::GaussianBlur(img, img, cv::Size(), 1.0);
  for (const std::vector<double>& scales : {std::vector<double>{4.0, 8.0}, std::vector<double>{2.5, 3.0, 1.3}})
    for (const cv::Size input : {cv::Size(256, 256), cv::Size(320, 192), cv::Size(16, 16)}) {
      BuiltinBackboneParams p;
      p.scales = scales;
      p.colour_weight = 0.3;
      const FeatureGrid fast = makeBuiltinBackbone(p)->extract({img}, input).front();
      p.reference = true;
      const FeatureGrid ref = makeBuiltinBackbone(p)->extract({img}, input).front();
      ASSERT_EQ(fast.data.size(), ref.data.size());
      float worst = 0;
      for (size_t i = 0; i < fast.data.size(); ++i) worst = std::max(worst, std::abs(fast.data[i] - ref.data[i]));
      EXPECT_LT(worst, 2e-4f) << "scales " << scales.size() << ", input " << input;
    }
}

namespace {

// Mean cosine of the best buddies between two images' binned descriptors.
double meanBuddyCosine(Backbone& b, const cv::Mat& d, const cv::Mat& c) {
  const auto grids = b.extract({d, c}, {256, 256});
  const PatchMatches bb = bestBuddies(patchSimilarity(grids[0], grids[1], Binning::LogHierarchy1));
  double sum = 0;
  for (const PatchMatch& m : bb) sum += m.cosine;
  return bb.empty() ? 0.0 : sum / static_cast<double>(bb.size());
}

}  // namespace

// Why the centred variant exists: two unrelated noise images (what the benchmark's perturbation leaves of erased or
// wrapped areas) look alike to the plain descriptor, whose near-uniform histograms match with cosines near 1, but
// not to the centred one. Real structure still matches: a translated photo keeps its buddies right.
TEST(BuiltinBackbone, CentredCellsSeparateNoiseFromStructure) {
  cv::Mat noise_a(256, 256, CV_8UC3), noise_b(256, 256, CV_8UC3);
  cv::randu(noise_a, 0, 255);
  cv::randu(noise_b, 0, 255);
  auto plain = openBackbone("builtin");
  auto centred = openBackbone("builtin-centred");
  EXPECT_EQ(centred->name(), "builtin-centred");
  const double plain_noise = meanBuddyCosine(*plain, noise_a, noise_b);
  const double centred_noise = meanBuddyCosine(*centred, noise_a, noise_b);
  std::cout << "[ builtin  ] noise-to-noise buddy cosine: plain " << plain_noise << ", centred " << centred_noise
            << "\n";
  EXPECT_GT(plain_noise, 0.9);
  EXPECT_LT(centred_noise, 0.7);
  const cv::Mat photo = klimtOrSkip();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  EXPECT_GT(correctShare(*centred, photo, 48, 32, Binning::LogHierarchy1, 1.0), 0.9);
  EXPECT_GT(correctShare(*centred, photo, 40, 24, Binning::LogHierarchy1, 12.0), 0.9);
}
