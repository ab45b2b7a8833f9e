// Explicit memory of the ViT engine: one model run from two threads at once, each with its own ViTWorkspace, gives
// the features it gives one call at a time; two models on two threads likewise; the workspace reports its size.
#include <gtest/gtest.h>

#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/preprocess.h"
#include "artvs/engine/vit_checkpoint.h"
#include "artvs/engine/vit_model.h"
#include "common/test_support.h"
#include "vit_fixture_support.h"

namespace artvs {
namespace {

struct Input {
  ImageTensor tensor;
  std::vector<FeatureGrid> expected;  // one call at a time
};

std::vector<Input> fixtureInputs(const std::filesystem::path& dir, ViTModel& model) {
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  std::vector<Input> inputs;
  for (const test::FixtureCase& c : folder.cases) {
    const cv::Mat bgr = cv::imread((dir / (c.name + ".png")).string(), cv::IMREAD_COLOR);
    Input in{preprocessImage(bgr, {c.width, c.height}, model.inputMean(), model.inputStd()), {}};
    in.expected = model.forward({in.tensor.chw.data()}, c.height, c.width);
    inputs.push_back(std::move(in));
  }
  return inputs;
}

// Runs every input `rounds` times on `model` with `workspace`, from the calling thread, and checks each result.
void runAll(ViTModel& model, ViTWorkspace& workspace, const std::vector<Input>& inputs, int rounds, int* mismatches) {
  for (int r = 0; r < rounds; ++r)
    for (const Input& in : inputs) {
      const auto got = model.forward({in.tensor.chw.data()}, in.tensor.height, in.tensor.width, workspace);
      if (got.front().data != in.expected.front().data) ++*mismatches;
    }
}

// Two runAll calls at the same time on two threads; returns their mismatch counts.
std::pair<int, int> runOnTwoThreads(ViTModel& ma, ViTWorkspace& wa, const std::vector<Input>& ia, ViTModel& mb,
                                    ViTWorkspace& wb, const std::vector<Input>& ib, int rounds) {
  int bad_a = 0, bad_b = 0;
  std::thread ta(runAll, std::ref(ma), std::ref(wa), std::cref(ia), rounds, &bad_a);
  std::thread tb(runAll, std::ref(mb), std::ref(wb), std::cref(ib), rounds, &bad_b);
  ta.join();
  tb.join();
  return {bad_a, bad_b};
}

TEST(ViTWorkspace, OneModelTwoThreadsEachWithItsOwnWorkspace) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/dinov3_vits16");
  const ViTCheckpoint c = loadViTCheckpoint(dir.string());
  ViTModel model(c.config, c.weights, Precision::F32, PosInterp::Hf, /*threads=*/1);
  const std::vector<Input> inputs = fixtureInputs(dir, model);
  ASSERT_GE(inputs.size(), 3u);
  EXPECT_GT(model.workspaceBytes(), 0u);
  // Each thread walks the cases in its own order, so the two run different shapes at the same time.
  std::vector<Input> reversed(inputs.rbegin(), inputs.rend());
  ViTWorkspace a, b;
  EXPECT_EQ(runOnTwoThreads(model, a, inputs, model, b, reversed, 3), std::make_pair(0, 0));
  // Sized once per shape: the largest case's buffers, reported.
  EXPECT_GT(a.bytes(), 0u);
  EXPECT_EQ(a.bytes(), b.bytes());
}

TEST(ViTWorkspace, TwoModelsOnTwoThreads) {
  ARTVS_REQUIRE_SHARED(dino, "fixtures/vit/dinov3_vits16");
  ARTVS_REQUIRE_SHARED(radio, "fixtures/vit/cradiov3_b16");
  const ViTCheckpoint cd = loadViTCheckpoint(dino.string()), cr = loadViTCheckpoint(radio.string());
  ViTModel md(cd.config, cd.weights, Precision::F32, PosInterp::Hf, 1);
  ViTModel mr(cr.config, cr.weights, Precision::F32, PosInterp::Hf, 1);
  const std::vector<Input> in_d = fixtureInputs(dino, md), in_r = fixtureInputs(radio, mr);
  ViTWorkspace wd, wr;
  EXPECT_EQ(runOnTwoThreads(md, wd, in_d, mr, wr, in_r, 2), std::make_pair(0, 0));
  EXPECT_GT(wr.bytes(), wd.bytes());  // ViT-B activations are wider than ViT-S ones
}

}  // namespace
}  // namespace artvs
