// The ViT engine against the golden fixtures: every case of every folder, f32 within 1e-4 (1e-3 hard limit), the
// embedding tensors, bf16 close to f32, and a batch equal to one image at a time.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/preprocess.h"
#include "artvs/backbone/vit_backbone.h"
#include "artvs/core/error.h"
#include "artvs/engine/dnnl_linear.h"
#include "common/test_support.h"
#include "vit_fixture_support.h"

namespace artvs {
namespace {

class VitFixture : public ::testing::TestWithParam<std::string> {};

cv::Mat readCaseImage(const std::filesystem::path& dir, const test::FixtureCase& c) {
  const cv::Mat bgr = cv::imread((dir / (c.name + ".png")).string(), cv::IMREAD_COLOR);
  EXPECT_EQ(bgr.rows, c.height);
  EXPECT_EQ(bgr.cols, c.width);
  return bgr;
}

TEST_P(VitFixture, F32MatchesGoldenOutputs) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/" + GetParam());
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  auto backbone = openViTBackbone(dir.string(), folder.options);
  ASSERT_FALSE(folder.cases.empty());
  for (const test::FixtureCase& c : folder.cases) {
    const cv::Mat bgr = readCaseImage(dir, c);
    const NpyArray expected = readNpy((dir / (c.name + ".npy")).string());
    const FeatureGrid grid = backbone->extract({bgr}, {c.width, c.height}).front();
    ASSERT_EQ(expected.shape, (std::vector<size_t>{size_t(grid.rows), size_t(grid.cols), size_t(grid.dim)})) << c.name;
    const float error = test::maxAbsDifference(grid.data, expected.data);
    std::cout << "[ fixture  ] " << GetParam() << "/" << c.name << " f32 max |diff| = " << error << "\n";
    RecordProperty(GetParam() + "_" + c.name + "_max_abs_diff", std::to_string(error));
    EXPECT_LE(error, 1e-4f) << c.name;
  }
}

TEST_P(VitFixture, EmbeddingMatchesGoldenTokens) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/" + GetParam());
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  auto backbone = openViTBackbone(dir.string(), folder.options);
  for (const test::FixtureCase& c : folder.cases) {
    const ViTModel& model = backbone->model();
    const ImageTensor input =
        preprocessImage(readCaseImage(dir, c), {c.width, c.height}, model.inputMean(), model.inputStd());
    const NpyArray expected = readNpy((dir / (c.name + ".embed.npy")).string());
    const std::vector<float> tokens = backbone->model().embed(input.chw.data(), c.height, c.width);
    ASSERT_EQ(tokens.size(), expected.data.size()) << c.name;
    const float error = test::maxAbsDifference(tokens, expected.data);
    std::cout << "[ fixture  ] " << GetParam() << "/" << c.name << " embed max |diff| = " << error << "\n";
    EXPECT_LE(error, 1e-4f) << c.name;
  }
}

TEST_P(VitFixture, Bf16IsCloseToF32) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/" + GetParam());
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  BackboneOptions bf16 = folder.options;
  bf16.precision = Precision::BF16;
  if (!dnnlHasBf16Matmul()) {
    EXPECT_THROW(openViTBackbone(dir.string(), bf16), Error) << "bf16 without a bf16 matmul must be refused";
    GTEST_SKIP() << "oneDNN has no bf16 matmul on this CPU (needs AVX-512): bf16 refused with a clear error";
  }
  auto f32_backbone = openViTBackbone(dir.string(), folder.options);
  auto bf16_backbone = openViTBackbone(dir.string(), bf16);
  for (const test::FixtureCase& c : folder.cases) {
    const cv::Mat bgr = readCaseImage(dir, c);
    const FeatureGrid a = f32_backbone->extract({bgr}, {c.width, c.height}).front();
    const FeatureGrid b = bf16_backbone->extract({bgr}, {c.width, c.height}).front();
    const double cosine = test::meanTokenCosine(a, b);
    std::cout << "[ fixture  ] " << GetParam() << "/" << c.name << " bf16 mean cosine to f32 = " << cosine << "\n";
    EXPECT_GE(cosine, 0.999) << c.name;
    EXPECT_GT(test::maxAbsDifference(a.data, b.data), 1e-5f) << c.name << ": bf16 gave the f32 result, not a bf16 pass";
  }
}

TEST_P(VitFixture, BatchEqualsOneImageAtATime) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/" + GetParam());
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  auto backbone = openViTBackbone(dir.string(), folder.options);
  // Different images at one input size: every case image resized to the first case's size, plus a flipped one.
  const test::FixtureCase& first = folder.cases.front();
  const cv::Size size(first.width, first.height);
  std::vector<cv::Mat> images;
  for (const test::FixtureCase& c : folder.cases) images.push_back(readCaseImage(dir, c));
  cv::Mat flipped;
  cv::flip(images.front(), flipped, 1);
  images.push_back(flipped);
  const std::vector<FeatureGrid> batch = backbone->extract(images, size);
  ASSERT_EQ(batch.size(), images.size());
  for (size_t i = 0; i < images.size(); ++i) {
    const FeatureGrid single = backbone->extract({images[i]}, size).front();
    EXPECT_LE(test::maxAbsDifference(batch[i].data, single.data), 1e-5f) << "image " << i;
  }
  // The images differ, so their features must too (the batch does not repeat one image).
  EXPECT_GT(test::maxAbsDifference(batch[0].data, batch.back().data), 1e-2f);
}

// The layers run with each thread on its own share of the token rows: any thread count gives the same features
// (three threads on two cores: uneven shares, and a share per thread still). A share that was skipped or done
// twice, or a missing barrier before attention, shows up as a large difference here.
TEST_P(VitFixture, ThreadCountDoesNotChangeTheResult) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/" + GetParam());
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  const test::FixtureCase& c = folder.cases.front();
  const cv::Mat bgr = readCaseImage(dir, c);
  const NpyArray expected = readNpy((dir / (c.name + ".npy")).string());
  for (const Precision precision : {Precision::F32, Precision::BF16}) {
    if (precision == Precision::BF16 && !dnnlHasBf16Matmul()) {
      std::cout << "[ skipped  ] bf16 pass: oneDNN has no bf16 matmul on this CPU (needs AVX-512)\n";
      continue;
    }
    std::vector<FeatureGrid> grids;
    for (const int threads : {1, 2, 3}) {
      BackboneOptions options = folder.options;
      options.precision = precision;
      options.threads = threads;
      grids.push_back(openViTBackbone(dir.string(), options)->extract({bgr, bgr}, {c.width, c.height}).back());
    }
    for (size_t i = 1; i < grids.size(); ++i)
      EXPECT_LE(test::maxAbsDifference(grids[0].data, grids[i].data), 1e-5f) << c.name << " threads case " << i;
    if (precision == Precision::F32) {
      EXPECT_LE(test::maxAbsDifference(grids[0].data, expected.data), 1e-4f) << c.name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Folders, VitFixture,
                         ::testing::Values("dinov2_vits14_hf", "dinov2_vits14_official", "dinov2_vits14_reg",
                                           "dinov3_vits16", "cradiov3_b16"));

}  // namespace
}  // namespace artvs
