#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"
#include "artvs/servoing/vit_methods.h"

#include <memory>

using namespace artvs;

namespace {

// 512 x 512 test images made of 32 x 32 blocks of 16 px; block (bx, by) carries the identity of a desired block in
// its colour (B = 8 bx, G = 8 by) or is "junk" (R = 255).
constexpr int kBlocks = 32, kBlockPx = 16, kSide = kBlocks * kBlockPx;

// A test double with exact matching: the token of a patch is the one-hot code of the block under its centre (zero
// for junk), so best buddies are exactly the patches that show the same desired block. Counts its calls.
class BlockCodeBackbone : public Backbone {
 public:
  struct Call {
    size_t batch;
    cv::Size input;
  };
  std::vector<Call> calls;

  std::string name() const override { return "block-code"; }
  int patchSize() const override { return 16; }
  int nativeSize() const override { return 256; }
  int tokenDim() const override { return kBlocks * kBlocks; }

  std::vector<FeatureGrid> extract(const std::vector<cv::Mat>& images, cv::Size input) override {
    calls.push_back({images.size(), input});
    std::vector<FeatureGrid> out;
    for (const cv::Mat& img : images) {
      FeatureGrid g(input.height / 16, input.width / 16, tokenDim());
      for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) {
          // Patch centre in the input, read in the original image (what resizing then sampling would see).
          const int x = static_cast<int>((c + 0.5) * 16 * img.cols / input.width);
          const int y = static_cast<int>((r + 0.5) * 16 * img.rows / input.height);
          const cv::Vec3b px = img.at<cv::Vec3b>(y, x);
          if (px[2] == 255) continue;
          g.token(r, c)[px[0] / 8 + kBlocks * (px[1] / 8)] = 1.0f;
        }
      out.push_back(std::move(g));
    }
    return out;
  }
};

// Block (bx, by) shows desired block (bx + sx, by + sy), junk where that falls outside.
cv::Mat shiftedImage(int sx, int sy) {
  cv::Mat img(kSide, kSide, CV_8UC3);
  for (int by = 0; by < kBlocks; ++by)
    for (int bx = 0; bx < kBlocks; ++bx) {
      const int dx = bx + sx, dy = by + sy;
      const bool inside = dx >= 0 && dx < kBlocks && dy >= 0 && dy < kBlocks;
      const cv::Scalar colour = inside ? cv::Scalar(8 * dx, 8 * dy, 0) : cv::Scalar(0, 0, 255);
      img(cv::Rect(bx * kBlockPx, by * kBlockPx, kBlockPx, kBlockPx)).setTo(colour);
    }
  return img;
}

Frame frame(const cv::Mat& image) { return Frame{image, cv::Mat(), std::nullopt}; }

VitMethodParams exactParams() {
  VitMethodParams p;
  p.binning = Binning::None;  // one-hot tokens: binning would blur the exact codes at edges
  return p;
}

}  // namespace

TEST(VitVsMethod, MatchesShiftedViewExactlyInOriginalPixels) {
  auto backbone = std::make_shared<BlockCodeBackbone>();
  VitVsMethod m(backbone, exactParams());
  EXPECT_EQ(m.name(), "vitvs");
  m.setDesired(frame(shiftedImage(0, 0)), 1);
  // Current patch c (centre 16 + 32 c) shows desired block 1 + 2 c + 4, i.e. desired patch c + 2: 64 px to the right.
  const MethodStep step = m.match(frame(shiftedImage(4, 0)));
  EXPECT_EQ(step.phase, Phase::Coarse);
  EXPECT_EQ(step.candidates, 14 * 16);  // the two rightmost patch columns show junk
  ASSERT_EQ(step.matches.size(), 24u);
  for (const Correspondence& c : step.matches) {
    EXPECT_DOUBLE_EQ(c.desired.x() - c.current.x(), 64.0);
    EXPECT_DOUBLE_EQ(c.desired.y(), c.current.y());
    EXPECT_DOUBLE_EQ(std::fmod(c.current.x() - 16.0, 32.0), 0.0);  // patch centres, sub-pixel exact
    EXPECT_FLOAT_EQ(static_cast<float>(c.score), 1.0f);
  }
  // Desired encoded once in setDesired, one call per iteration, at the native size.
  ASSERT_EQ(backbone->calls.size(), 2u);
  EXPECT_EQ(backbone->calls[1].input, cv::Size(256, 256));
}

TEST(VitVsMethod, FewerThanFourPairsGiveNoCorrespondences) {
  auto backbone = std::make_shared<BlockCodeBackbone>();
  VitVsMethod m(backbone, exactParams());
  m.setDesired(frame(shiftedImage(0, 0)), 1);
  const MethodStep step = m.match(frame(shiftedImage(kBlocks, 0)));  // all junk: only the tie pair (0, 0) survives
  EXPECT_LT(step.candidates, 4);
  EXPECT_TRUE(step.matches.empty());
}

TEST(VitVsMethod, SameSeedSameSamplesAndInputSizeIsHonoured) {
  VitMethodParams p = exactParams();
  p.size = {512, 512};
  auto run = [&](uint64_t seed) {
    auto backbone = std::make_shared<BlockCodeBackbone>();
    VitVsMethod m(backbone, p);
    m.setDesired(frame(shiftedImage(0, 0)), seed);
    const MethodStep s = m.match(frame(shiftedImage(2, 0)));
    EXPECT_EQ(backbone->calls.back().input, cv::Size(512, 512));
    return s.matches;
  };
  const Correspondences a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), 24u);
  bool differs = false;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].current, b[i].current);
    differs |= a[i].current != c[i].current;
  }
  EXPECT_TRUE(differs);
  EXPECT_DOUBLE_EQ(a[0].desired.x() - a[0].current.x(), 32.0);  // 2 blocks of 16 px at full resolution
}

TEST(VitVsMethod, RejectsInputNotMultipleOfPatch) {
  VitMethodParams p;
  p.size = {300, 300};
  EXPECT_THROW(VitVsMethod(std::make_shared<BlockCodeBackbone>(), p), Error);
}

TEST(ArtVsMethod, SwitchesOncePermanentlyWhenErrorFallsBelowTau) {
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, exactParams());
  EXPECT_EQ(m.name(), "artvs");
  m.setDesired(frame(shiftedImage(0, 0)), 3);
  ASSERT_EQ(backbone->calls.size(), 1u);

  MethodStep s = m.match(frame(shiftedImage(4, 0)));  // e = 64 px: e_0
  EXPECT_EQ(s.phase, Phase::Coarse);
  ASSERT_TRUE(m.initialError().has_value());
  EXPECT_DOUBLE_EQ(*m.initialError(), 64.0);
  EXPECT_DOUBLE_EQ(meanPixelError(s.matches), 64.0);

  s = m.match(frame(shiftedImage(2, 0)));  // e = 32: ratio 0.5, stay coarse
  EXPECT_EQ(s.phase, Phase::Coarse);
  EXPECT_EQ(m.phase(), Phase::Coarse);

  s = m.match(frame(shiftedImage(0, 0)));  // e = 0 < 0.2 e_0: this step is coarse, the next ones tiled
  EXPECT_EQ(s.phase, Phase::Coarse);
  EXPECT_EQ(m.phase(), Phase::Tiled);
  EXPECT_DOUBLE_EQ(*m.initialError(), 64.0);

  const size_t calls_before_tiles = backbone->calls.size();
  s = m.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(s.phase, Phase::Tiled);
  // 512 / 256 -> 2 x 2 tiles of 16 x 16 patches, one block per patch: every patch is its own buddy.
  EXPECT_EQ(s.candidates, 4 * 256);
  ASSERT_EQ(s.matches.size(), 24u);
  for (const Correspondence& c : s.matches) {
    EXPECT_NEAR((c.current - c.desired).norm(), 0.0, 1e-9);
    EXPECT_GE(c.tile, 0);
    EXPECT_LT(c.tile, 4);
  }

  // A large error again does not switch back.
  s = m.match(frame(shiftedImage(4, 0)));
  EXPECT_EQ(s.phase, Phase::Tiled);
  EXPECT_EQ(m.phase(), Phase::Tiled);
  ASSERT_FALSE(s.matches.empty());
  for (const Correspondence& c : s.matches) EXPECT_DOUBLE_EQ(c.desired.x() - c.current.x(), 64.0);

  // Desired tiles were encoded exactly once: first tiled iteration = desired tiles + current tiles, then only
  // the current tiles, each a single batch of 4 at S x S.
  ASSERT_EQ(backbone->calls.size(), calls_before_tiles + 3);
  for (size_t i = calls_before_tiles; i < backbone->calls.size(); ++i) {
    EXPECT_EQ(backbone->calls[i].batch, 4u);
    EXPECT_EQ(backbone->calls[i].input, cv::Size(256, 256));
  }
}

TEST(ArtVsMethod, InitialErrorIsTheFirstSuccessfulIteration) {
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, exactParams());
  m.setDesired(frame(shiftedImage(0, 0)), 3);
  MethodStep s = m.match(frame(shiftedImage(kBlocks, 0)));  // fails: no e_0
  EXPECT_TRUE(s.matches.empty());
  EXPECT_FALSE(m.initialError().has_value());
  s = m.match(frame(shiftedImage(0, 2)));  // e = 32 (vertical)
  ASSERT_TRUE(m.initialError().has_value());
  EXPECT_DOUBLE_EQ(*m.initialError(), 32.0);
  s = m.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(m.phase(), Phase::Tiled);

  // setDesired starts a new run: coarse again, e_0 forgotten, desired tiles re-encoded.
  m.setDesired(frame(shiftedImage(0, 0)), 4);
  EXPECT_EQ(m.phase(), Phase::Coarse);
  EXPECT_FALSE(m.initialError().has_value());
}

// The coarse fallback (issue 25): a native pass that gives no command moves the coarse phase to the fallback input
// in the same iteration; off, the same pass is a skipped iteration.
TEST(ArtVsMethod, CoarseFallbackTakesOverWhenTheNativePassGivesNoCommand) {
  VitMethodParams p = exactParams();
  p.min_matches = 300;  // a 4-block shift leaves 224 buddies on the 16 x 16 native grid, 896 on the 32 x 32 one
  {
    ArtVsMethod off(std::make_shared<BlockCodeBackbone>(), p);
    off.setDesired(frame(shiftedImage(0, 0)), 3);
    const MethodStep s = off.match(frame(shiftedImage(4, 0)));
    EXPECT_TRUE(s.matches.empty());
    EXPECT_FALSE(s.coarse_fallback);
  }
  p.coarse_fallback_size = 512;
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, p);
  m.setDesired(frame(shiftedImage(0, 0)), 3);
  MethodStep s = m.match(frame(shiftedImage(4, 0)));
  EXPECT_TRUE(s.coarse_fallback);
  EXPECT_EQ(s.phase, Phase::Coarse);
  EXPECT_EQ(s.candidates, 28 * 32);
  ASSERT_EQ(s.matches.size(), 24u);
  for (const Correspondence& c : s.matches) EXPECT_DOUBLE_EQ(c.desired.x() - c.current.x(), 64.0);
  ASSERT_TRUE(m.initialError().has_value());
  EXPECT_DOUBLE_EQ(*m.initialError(), 64.0);
  // setDesired (256), the native pass (256), the desired at 512, the current at 512; then one call at 512 each.
  ASSERT_EQ(backbone->calls.size(), 4u);
  EXPECT_EQ(backbone->calls[1].input, cv::Size(256, 256));
  EXPECT_EQ(backbone->calls[2].input, cv::Size(512, 512));
  EXPECT_EQ(backbone->calls[3].input, cv::Size(512, 512));
  s = m.match(frame(shiftedImage(0, 0)));  // e = 0 < 0.2 e_0: switch, as at the native input
  EXPECT_TRUE(s.coarse_fallback);
  EXPECT_EQ(backbone->calls.size(), 5u);
  EXPECT_EQ(m.phase(), Phase::Tiled);
  // A new run starts at the native input again (and falls back again: the same native pass fails).
  m.setDesired(frame(shiftedImage(0, 0)), 4);
  const size_t before = backbone->calls.size();
  EXPECT_TRUE(m.match(frame(shiftedImage(4, 0))).coarse_fallback);
  ASSERT_EQ(backbone->calls.size(), before + 3);
  EXPECT_EQ(backbone->calls[before].input, cv::Size(256, 256));
}

// ... and so does a coarse phase that has not switched after coarse_fallback_after iterations, with e_0 measured
// afresh at the fallback input (the native e_0 may come from wrong matches).
TEST(ArtVsMethod, CoarseFallbackTakesOverAfterItsIterationBudget) {
  VitMethodParams p = exactParams();
  p.coarse_fallback_size = 512;
  p.coarse_fallback_after = 2;
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, p);
  m.setDesired(frame(shiftedImage(0, 0)), 3);
  EXPECT_FALSE(m.match(frame(shiftedImage(4, 0))).coarse_fallback);  // e_0 = 64 at the native input
  EXPECT_FALSE(m.match(frame(shiftedImage(2, 0))).coarse_fallback);  // 32 / 64: stays coarse
  EXPECT_DOUBLE_EQ(*m.initialError(), 64.0);
  const MethodStep s = m.match(frame(shiftedImage(2, 0)));  // the third coarse iteration runs at 512
  EXPECT_TRUE(s.coarse_fallback);
  EXPECT_EQ(backbone->calls.back().input, cv::Size(512, 512));
  ASSERT_TRUE(m.initialError().has_value());
  EXPECT_DOUBLE_EQ(*m.initialError(), 32.0);
  m.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(m.phase(), Phase::Tiled);
}

TEST(ArtVsMethod, CoarseFallbackSettingsAreChecked) {
  VitMethodParams p = exactParams();
  p.coarse_fallback_size = 500;  // not a multiple of 16
  EXPECT_THROW(ArtVsMethod(std::make_shared<BlockCodeBackbone>(), p), Error);
  p.coarse_fallback_size = -16;
  EXPECT_THROW(validate(p), Error);
  p.coarse_fallback_size = 512;
  p.coarse_fallback_after = 0;
  EXPECT_THROW(validate(p), Error);
  p.coarse_fallback_after = 200;
  EXPECT_THROW(VitVsMethod(std::make_shared<BlockCodeBackbone>(), p), Error);  // ART-VS's coarse phase only
}

TEST(ArtVsMethod, HonoursTauAndGridOverride) {
  VitMethodParams p = exactParams();
  p.tau = 0.6;  // 32 / 64 = 0.5 < 0.6 switches
  p.grid = 4;   // 4 x 4 tiles of 256 on a 1024 canvas
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, p);
  m.setDesired(frame(shiftedImage(0, 0)), 5);
  m.match(frame(shiftedImage(4, 0)));
  m.match(frame(shiftedImage(2, 0)));
  EXPECT_EQ(m.phase(), Phase::Tiled);
  const MethodStep s = m.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(backbone->calls.back().batch, 16u);
  // 16 tiles: quota max(4, 24 / 16) = 4 per tile, pooled top 24.
  EXPECT_EQ(s.matches.size(), 24u);
  for (const Correspondence& c : s.matches) EXPECT_NEAR((c.current - c.desired).norm(), 0.0, 1e-9);
}

TEST(ArtVsMethod, TiledPhaseUsesItsOwnBackboneWhenGiven) {
  auto coarse = std::make_shared<BlockCodeBackbone>(), tiled = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(coarse, exactParams(), tiled);
  m.setDesired(frame(shiftedImage(0, 0)), 3);
  m.match(frame(shiftedImage(4, 0)));
  m.match(frame(shiftedImage(0, 0)));  // switches
  ASSERT_EQ(m.phase(), Phase::Tiled);
  const size_t coarse_calls = coarse->calls.size();
  EXPECT_TRUE(tiled->calls.empty());
  const MethodStep s = m.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(s.phase, Phase::Tiled);
  EXPECT_EQ(s.candidates, 4 * 256);
  EXPECT_EQ(coarse->calls.size(), coarse_calls);  // the coarse backbone saw no tile
  ASSERT_EQ(tiled->calls.size(), 2u);             // desired tiles once, then the current tiles
  for (const auto& call : tiled->calls) EXPECT_EQ(call.batch, 4u);

  // A tiled backbone with another patch grid cannot share the coarse phase's geometry.
  class OtherNative : public BlockCodeBackbone {
   public:
    int nativeSize() const override { return 224; }
  };
  EXPECT_THROW(ArtVsMethod(coarse, exactParams(), std::make_shared<OtherNative>()), Error);
}

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/backbone/builtin_backbone.h"

// refine_matches (OURS): near the goal the tiled phase pairs patch centres, so a view moved by a few pixels gives
// (mostly) zero errors; refined, every pair measures the true shift.
TEST(ArtVsMethod, RefinedTiledMatchesMeasureASubpatchShift) {
  const char* path = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "visp-images-data not installed";
  cv::Mat desired;
  cv::resize(cv::imread(path, cv::IMREAD_COLOR), desired, cv::Size(960, 720), 0, 0, cv::INTER_AREA);
  const double dx = 5.4, dy = -3.2;
  cv::Mat current;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::warpAffine(desired, current, shift, desired.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  std::shared_ptr<Backbone> backbone = makeBuiltinBackbone();
  const auto medianShift = [&](bool refine) {
    VitMethodParams p;
    p.phase = Phase::Tiled;
    p.refine_matches = refine;
    ArtVsMethod m(backbone, p);
    m.setDesired(frame(desired), 3);
    const MethodStep step = m.match(frame(current));
    EXPECT_GE(step.matches.size(), 16u);
    std::vector<double> x, y;
    for (const Correspondence& c : step.matches) {
      x.push_back(c.current.x() - c.desired.x());
      y.push_back(c.current.y() - c.desired.y());
    }
    std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
    std::nth_element(y.begin(), y.begin() + y.size() / 2, y.end());
    return Eigen::Vector2d(x[x.size() / 2], y[y.size() / 2]);
  };
  const Eigen::Vector2d refined = medianShift(true), plain = medianShift(false);
  EXPECT_LT((refined - Eigen::Vector2d(dx, dy)).norm(), 0.3) << refined.transpose();
  EXPECT_GT((plain - Eigen::Vector2d(dx, dy)).norm(), 2.0) << plain.transpose() << " (patch centres)";
}

// match_filter (OURS): best buddies that disagree with the dominant homography are not drawn.
TEST(VitVsMethod, HomographyFilterDropsBuddiesOffTheDominantShift) {
  cv::Mat current = shiftedImage(4, 0);
  // Ten patch-centre blocks (odd indices) show desired blocks of columns 1 and 3, which the shifted view shows
  // nowhere else: exact best buddies by appearance, wrong by geometry.
  for (int i = 0; i < 10; ++i) {
    const int bx = 9 + 2 * (i % 5), by = 3 + 4 * i % 28, dx = 1 + 2 * (i % 2), dy = (1 + 6 * i) % kBlocks;
    current(cv::Rect(bx * kBlockPx, by * kBlockPx, kBlockPx, kBlockPx)).setTo(cv::Scalar(8 * dx, 8 * dy, 0));
  }
  const auto offShift = [&](MatchFilter filter) {
    auto backbone = std::make_shared<BlockCodeBackbone>();
    VitMethodParams p = exactParams();
    p.match_filter = filter;
    p.matches = 200;  // draw every buddy
    VitVsMethod m(backbone, p);
    m.setDesired(frame(shiftedImage(0, 0)), 1);
    int off = 0;
    for (const Correspondence& c : m.match(frame(current)).matches)
      off += std::abs(c.desired.x() - c.current.x() - 64.0) > 1e-9 || std::abs(c.desired.y() - c.current.y()) > 1e-9;
    return off;
  };
  EXPECT_GT(offShift(MatchFilter::None), 0) << "the test needs wrong buddies";
  EXPECT_EQ(offShift(MatchFilter::Homography), 0);
}

// ---- ROI mode (METHOD.md section 7) ----

namespace {

VitMethodParams roiParams() {
  VitMethodParams p = exactParams();
  p.roi = true;
  return p;
}

// The box padded as the method pads the desired one (0.1 of its size per side): the tracked box of the same view.
cv::Rect2d padBoxForTest(const cv::Rect2d& b) {
  return {b.x - 0.1 * b.width, b.y - 0.1 * b.height, 1.2 * b.width, 1.2 * b.height};
}

Frame roiFrame(const cv::Mat& image, const cv::Rect2d& box, const cv::Mat& mask = {}) {
  Frame f(image, cv::Mat());
  f.roi = box;
  f.roi_mask = mask;
  return f;
}

}  // namespace

TEST(RoiMode, CoarseMatchesInsideTheBoxesMapBackToTheImage) {
  // The view shows the desired blocks 64 px to the left; the tracked box follows them there. Both crops are matched
  // at 256 x 256; the pairs, back in image pixels, show the 64 px shift (within one 16 px block: the two crops are
  // sampled at different scales) and lie inside their boxes.
  const cv::Rect2d desired_box(128, 128, 224, 160);
  const cv::Rect2d padded(128 - 22.4, 128 - 16, 224 * 1.2, 160 * 1.2),
      tracked(padded.x - 64, padded.y, padded.width, padded.height);
  for (const bool artvs : {false, true}) {
    auto backbone = std::make_shared<BlockCodeBackbone>();
    std::unique_ptr<ServoMethod> m;
    if (artvs) m = std::make_unique<ArtVsMethod>(backbone, roiParams());
    else m = std::make_unique<VitVsMethod>(backbone, roiParams());
    m->setDesired(roiFrame(shiftedImage(0, 0), desired_box), 3);
    const MethodStep step = m->match(roiFrame(shiftedImage(4, 0), tracked));
    ASSERT_GE(step.matches.size(), 20u) << m->name();
    double mean_dx = 0;
    for (const Correspondence& c : step.matches) {
      EXPECT_NEAR(c.desired.x() - c.current.x(), 64.0, 16.0) << m->name();
      EXPECT_NEAR(c.desired.y(), c.current.y(), 16.0) << m->name();
      EXPECT_TRUE(desired_box.contains({c.desired.x(), c.desired.y()})) << m->name() << ": " << c.desired.transpose();
      EXPECT_TRUE(tracked.contains({c.current.x(), c.current.y()})) << m->name() << ": " << c.current.transpose();
      mean_dx += (c.desired.x() - c.current.x()) / static_cast<double>(step.matches.size());
    }
    EXPECT_NEAR(mean_dx, 64.0, 2.0) << m->name();
    EXPECT_EQ(backbone->calls.back().input, cv::Size(256, 256));
  }
}

TEST(RoiMode, PatchesOutsideTheMaskNeverMatch) {
  // The box covers blocks 8-23 across, the mask its left half (blocks 8-15). With the mask every desired point lies
  // on the masked half; without it (the box alone) the right half matches too.
  const cv::Rect2d box(128, 128, 256, 192);
  cv::Mat mask = cv::Mat::zeros(kSide, kSide, CV_8UC1);
  mask(cv::Rect(128, 128, 128, 192)).setTo(255);
  for (const bool masked : {true, false}) {
    auto backbone = std::make_shared<BlockCodeBackbone>();
    VitMethodParams p = roiParams();
    p.matches = 200;  // all of them
    VitVsMethod m(backbone, p);
    m.setDesired(roiFrame(shiftedImage(0, 0), box, masked ? mask : cv::Mat()), 3);
    const MethodStep step = m.match(roiFrame(shiftedImage(0, 0), padBoxForTest(box)));
    ASSERT_FALSE(step.matches.empty());
    const double right = std::max_element(step.matches.begin(), step.matches.end(), [](const auto& a, const auto& b) {
                           return a.desired.x() < b.desired.x();
                         })->desired.x();
    if (masked) EXPECT_LT(right, 256 + 8) << "a background patch matched";
    else EXPECT_GT(right, 300) << "without the mask the right half matches";
  }
}

TEST(RoiMode, CurrentPaddingFramesBothCropsAlikeAtTheGoal) {
  // At the goal the tracker gives the target's own box. Unpadded (the reference), the current crop is 1.2x smaller
  // than the padded desired one: the two patch grids differ and pairs of the same view are off by up to a patch.
  // Padded alike (roi_current_padding = roi_padding), the crops are the same pixels and every pair is exact.
  const cv::Rect2d box(128, 128, 224, 160);
  for (const double pad : {0.0, 0.1}) {
    auto backbone = std::make_shared<BlockCodeBackbone>();
    VitMethodParams p = roiParams();
    p.roi_current_padding = pad;
    VitVsMethod m(backbone, p);
    m.setDesired(roiFrame(shiftedImage(0, 0), box), 3);
    const MethodStep step = m.match(roiFrame(shiftedImage(0, 0), box));
    ASSERT_GE(step.matches.size(), 20u);
    double worst = 0;
    for (const Correspondence& c : step.matches) worst = std::max(worst, (c.desired - c.current).norm());
    if (pad == 0) EXPECT_GT(worst, 1.0) << "unpadded: the grids differ";
    else EXPECT_LT(worst, 1e-9) << "padded alike: exact pairs";
  }
  VitMethodParams bad = roiParams();
  bad.roi_current_padding = -0.1;
  EXPECT_THROW(VitVsMethod(std::make_shared<BlockCodeBackbone>(), bad), Error);
}

TEST(RoiMode, TiledGridFollowsTheBoxAspectWithItsQuota) {
  // A 512 x 200 box: 2 x 1 tiles of 256 (the reference's ceil(W / S) x ceil(H / S)). K = 6 gives the ROI quota
  // K_t = max(1, floor(6 / 2)) = 3 per tile; the full-image quota max(4, 3) = 4 would give 4 + 2.
  auto backbone = std::make_shared<BlockCodeBackbone>();
  VitMethodParams p = roiParams();
  p.matches = 6;
  p.phase = Phase::Tiled;
  p.roi_padding = 0;
  ArtVsMethod m(backbone, p);
  const cv::Rect2d box(0, 160, 512, 200);
  m.setDesired(roiFrame(shiftedImage(0, 0), box), 5);
  const MethodStep step = m.match(roiFrame(shiftedImage(0, 0), box));
  EXPECT_EQ(step.phase, Phase::Tiled);
  ASSERT_EQ(step.matches.size(), 6u);
  int per_tile[2] = {0, 0};
  for (const Correspondence& c : step.matches) {
    ASSERT_TRUE(c.tile == 0 || c.tile == 1) << c.tile;
    ++per_tile[c.tile];
    EXPECT_NEAR(c.desired.x(), c.current.x(), 1e-9);  // the same view: exact pairs, back in image pixels
    EXPECT_NEAR(c.desired.y(), c.current.y(), 1e-9);
    EXPECT_TRUE(box.contains({c.current.x(), c.current.y()}));
  }
  EXPECT_EQ(per_tile[0], 3);
  EXPECT_EQ(per_tile[1], 3);
  EXPECT_EQ(backbone->calls.back().batch, 2u);  // both tiles in one pass
}

TEST(RoiMode, MissingBoxesAndBadMasksAreClearErrors) {
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, roiParams());
  auto expectError = [](auto&& f, const std::string& part) {
    try {
      f();
      ADD_FAILURE() << "no error (expected '" << part << "')";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expectError([&] { m.setDesired(frame(shiftedImage(0, 0)), 1); }, "target box");
  expectError([&] { m.setDesired(roiFrame(shiftedImage(0, 0), {600, 600, 50, 50}), 1); }, "no pixel inside");
  expectError(
      [&] {
        m.setDesired(roiFrame(shiftedImage(0, 0), {10, 10, 50, 50}, cv::Mat::zeros(10, 10, CV_8UC1)), 1);
      },
      "mask");
  cv::Mat empty_mask = cv::Mat::zeros(kSide, kSide, CV_8UC1);
  expectError([&] { m.setDesired(roiFrame(shiftedImage(0, 0), {10, 10, 50, 50}, empty_mask), 1); }, "no target pixel");
  m.setDesired(roiFrame(shiftedImage(0, 0), {100, 100, 200, 200}), 1);
  expectError([&] { m.match(frame(shiftedImage(0, 0))); }, "tracked box");
  VitMethodParams bad = roiParams();
  bad.roi_max_side = 0;
  EXPECT_THROW(ArtVsMethod(backbone, bad), Error);
}

TEST(ArtVsMethod, ScheduledFirstTiledPassEncodesOnlyTheTilesOfTheSwitchingCoarseMatches) {
  VitMethodParams p = exactParams();
  p.matches = 8;  // 2 x 2 tiles, K_t = 4: the fewest tiles for 8 matches are 2, the seed at most 4
  p.tile_schedule = true;
  auto backbone = std::make_shared<BlockCodeBackbone>();
  ArtVsMethod m(backbone, p);
  m.setDesired(frame(shiftedImage(0, 0)), 3);
  m.match(frame(shiftedImage(4, 0)));  // e_0 = 64
  cv::Mat left_only = shiftedImage(0, 0);
  left_only(cv::Rect(kSide / 2, 0, kSide / 2, kSide)).setTo(cv::Scalar(0, 0, 255));  // the right half shows junk
  MethodStep s = m.match(frame(left_only));  // e = 0: switches, with matches in the left tiles (0 and 2) only
  ASSERT_EQ(m.phase(), Phase::Tiled);
  for (const Correspondence& c : s.matches) ASSERT_LT(c.desired.x(), kSide / 2);

  s = m.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(s.phase, Phase::Tiled);
  EXPECT_EQ(s.tiles_total, 4);
  EXPECT_EQ(s.tiles, 2);
  EXPECT_DOUBLE_EQ(s.tileShare(), 0.5);
  ASSERT_EQ(s.matches.size(), 8u);
  for (const Correspondence& c : s.matches) EXPECT_TRUE(c.tile == 0 || c.tile == 2) << c.tile;

  // Without the schedule the first tiled pass encodes every tile.
  p.tile_schedule = false;
  ArtVsMethod all(std::make_shared<BlockCodeBackbone>(), p);
  all.setDesired(frame(shiftedImage(0, 0)), 3);
  all.match(frame(shiftedImage(4, 0)));
  all.match(frame(left_only));
  s = all.match(frame(shiftedImage(0, 0)));
  EXPECT_EQ(s.tiles, 4);
  EXPECT_DOUBLE_EQ(s.tileShare(), 1.0);
}

// Issue 44: the tiled phase's candidates filtered by one homography. The current view shows the desired image except
// for its rightmost 8 block columns: the last 4 show the 4 before them, which show junk (a region that moved on its
// own: its best buddies are exact but agree with no single motion of the rest). Unfiltered, the kept set holds some
// of them; filtered, only pairs of the common (identity) motion.
TEST(ArtVsMethod, TiledFilterKeepsTheMatchesOfOneHomography) {
  cv::Mat current = shiftedImage(0, 0);
  for (int bx = kBlocks - 8; bx < kBlocks; ++bx)
    for (int by = 0; by < kBlocks; ++by)
      current(cv::Rect(bx * kBlockPx, by * kBlockPx, kBlockPx, kBlockPx))
          .setTo(bx < kBlocks - 4 ? cv::Scalar(0, 0, 255) : cv::Scalar(8 * (bx - 4), 8 * by, 0));
  const auto run = [&](MatchFilter filter) {
    VitMethodParams p = exactParams();
    p.phase = Phase::Tiled;
    p.tiled_filter = filter;
    ArtVsMethod m(std::make_shared<BlockCodeBackbone>(), p);
    m.setDesired(frame(shiftedImage(0, 0)), 7);
    return m.match(frame(current));
  };
  const auto moved = [](const MethodStep& s) {
    int n = 0;
    for (const Correspondence& c : s.matches) n += (c.desired - c.current).norm() > 1e-9;
    return n;
  };
  const MethodStep plain = run(MatchFilter::None), filtered = run(MatchFilter::Homography);
  ASSERT_EQ(plain.matches.size(), 24u);
  EXPECT_GT(moved(plain), 0);  // the region's pairs make it into the K
  ASSERT_GE(filtered.matches.size(), 8u);
  EXPECT_LE(filtered.matches.size(), 24u);
  EXPECT_EQ(moved(filtered), 0);
  VitMethodParams bad = exactParams();
  bad.tiled_filter_tolerance = 0;
  EXPECT_THROW(ArtVsMethod(std::make_shared<BlockCodeBackbone>(), bad), Error);
}
