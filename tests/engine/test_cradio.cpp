// C-RADIOv3 specifics (BACKBONES.md "C-RADIOv3-B numerics"): the older align-corners CPE rule against its golden
// outputs, the CPE resize on a hand-made table, and every loading error the issue lists, each with its message.
// The shared checks (f32 and embed against the fixture, bf16, batch, threads) run in test_vit_fixtures.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/vit_backbone.h"
#include "artvs/core/error.h"
#include "artvs/engine/position_encoding.h"
#include "artvs/engine/vit_checkpoint.h"
#include "checkpoint_writer.h"
#include "common/test_support.h"
#include "vit_fixture_support.h"

namespace artvs {
namespace {

using test::configError;
using test::loadError;

using nlohmann::json;

json fixtureConfig(const std::filesystem::path& dir) {
  std::ifstream in(dir / "config.json");
  return json::parse(in);
}

// A checkpoint folder with the fixture's weights (linked, not copied) and an edited config.
std::filesystem::path folderWithConfig(const std::filesystem::path& fixture, const json& config,
                                       const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_cradio_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "config.json") << config.dump(2);
  std::filesystem::create_symlink(std::filesystem::absolute(fixture / "model.safetensors"), dir / "model.safetensors");
  return dir;
}

TEST(CRadio, ConfigIsRecognisedByItsArchitecture) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/cradiov3_b16");
  const ViTConfig c = parseViTConfig(fixtureConfig(dir).dump(), "config.json");
  EXPECT_EQ(c.variant, ViTVariant::CRadioV3);
  EXPECT_EQ(c.hidden_size, 768);
  EXPECT_EQ(c.num_heads, 12);
  EXPECT_EQ(c.num_layers, 2);  // args.model_kwargs.depth overrides the timm default of 12
  EXPECT_EQ(c.mlp_hidden, 3072);
  EXPECT_EQ(c.num_cls_tokens, 4);  // four distinct teachers, one CLS token each
  EXPECT_EQ(c.num_registers, 4);
  EXPECT_EQ(c.prefixTokens(), 8);
  EXPECT_EQ(c.num_summary, 3);      // sam has no summary
  EXPECT_EQ(c.positionGrid(), 44);  // cpe_max_size 704 / 16
  EXPECT_EQ(c.native_size, 256);
  EXPECT_FALSE(c.final_norm);
  EXPECT_FALSE(c.patch_bias);
  EXPECT_DOUBLE_EQ(c.layer_norm_eps, 1e-6);
}

TEST(CRadio, RegisterCountFollowsTheRules) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/cradiov3_b16");
  json config = fixtureConfig(dir);
  config["args"]["cpe_num_registers"] = nullptr;
  config["args"]["register_multiple"] = 8;
  EXPECT_EQ(parseViTConfig(config.dump(), "c").num_registers, 4);  // 8 - 4 % 8
  config["args"]["register_multiple"] = nullptr;
  EXPECT_EQ(parseViTConfig(config.dump(), "c").num_registers, 0);
  config["args"]["cls_token_per_teacher"] = false;
  EXPECT_EQ(parseViTConfig(config.dump(), "c").num_cls_tokens, 1);
}

TEST(CRadio, UnsupportedOptionsAreClearErrors) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/cradiov3_b16");
  const json base = fixtureConfig(dir);
  const auto expectError = [&](json config, const std::string& needle) {
    const std::string msg = configError(config);
    EXPECT_NE(msg.find(needle), std::string::npos) << "expected '" << needle << "' in: " << msg;
  };
  json c = base;
  c["feature_normalizer_config"] = json::object({{"embed_dim", 768}});
  expectError(c, "\"feature_normalizer_config\" is set: not supported");
  c = base;
  c["adaptor_names"] = json::array({"clip"});
  expectError(c, "adaptors are not supported");
  c = base;
  c["vitdet_window_size"] = 8;
  expectError(c, "\"vitdet_window_size\" is set: not supported");
  c = base;
  c["args"]["model"] = "vit_large_patch16_v2_224";
  expectError(c, "args.model \"vit_large_patch16_v2_224\" is not supported");
  c = base;
  c["args"]["model_kwargs"]["embed_dim"] = 1024;
  expectError(c, "args.model_kwargs.embed_dim is not supported");
  c = base;
  c["args"]["model_norm"] = true;
  expectError(c, "args.model_norm = true is not supported");
  c = base;
  c["architectures"] = json::array({"SomethingElse"});
  expectError(c, "missing \"model_type\"");
  c = base;
  c["args"]["cpe_max_size"] = 700;
  expectError(c, "cpe_max_size is not a multiple of patch_size");
}

TEST(CRadio, TensorsThatDoNotMatchTheConfigAreNamed) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/cradiov3_b16");
  json config = fixtureConfig(dir);
  config["args"]["model_kwargs"]["depth"] = 3;
  std::string msg = loadError(folderWithConfig(dir, config, "depth3"));
  EXPECT_NE(msg.find("tensor 'radio_model.model.blocks.2.norm1.weight' is missing"), std::string::npos) << msg;
  config["args"]["model_kwargs"]["depth"] = 1;
  msg = loadError(folderWithConfig(dir, config, "depth1"));
  EXPECT_NE(msg.find("unexpected tensor 'radio_model.model.blocks.1."), std::string::npos) << msg;
  // Four summary teachers: the I64 summary_idxs of the file holds three.
  config = fixtureConfig(dir);
  config["args"]["teachers"][3]["use_summary"] = true;
  msg = loadError(folderWithConfig(dir, config, "summary4"));
  EXPECT_NE(msg.find("tensor 'radio_model.summary_idxs' has shape [3], expected [4]"), std::string::npos) << msg;
  // The loaded conditioner is the CLIP normalisation, read from the file.
  const ViTCheckpoint ok = loadViTCheckpoint(dir.string());
  EXPECT_EQ(ok.dtype, TensorDtype::BF16);
  ASSERT_EQ(ok.weights.input_mean.size(), 3u);
  EXPECT_NEAR(ok.weights.input_mean[0], 0.48145466f, 1e-7f);
  EXPECT_NEAR(ok.weights.input_std[2], 0.27577711f, 1e-7f);
}

TEST(CRadio, PositionRuleOptionsApplyToTheirModelOnly) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/cradiov3_b16");
  BackboneOptions options;
  options.pos_interp = PosInterp::Official;
  EXPECT_THROW(openViTBackbone(dir.string(), options), Error);
  ARTVS_REQUIRE_SHARED(dinov3, "fixtures/vit/dinov3_vits16");
  options.pos_interp = PosInterp::AlignCorners;
  try {
    openViTBackbone(dinov3.string(), options);
    ADD_FAILURE() << "align-corners accepted for DINOv3";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("applies to C-RADIOv3 only"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parsePosInterp("align-corners"), PosInterp::AlignCorners);
  EXPECT_THROW(parsePosInterp("bilinear"), Error);
}

// The pre-June-2025 rule (align_corners true) against its own golden outputs; the two rules differ by ~2, so the
// option must change the result and each must match its own file.
TEST(CRadio, AlignCornersRuleMatchesItsGoldenOutputs) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/vit/cradiov3_b16");
  const test::FixtureFolder folder = test::readFixtureFolder(dir);
  BackboneOptions options;
  options.pos_interp = PosInterp::AlignCorners;
  auto backbone = openViTBackbone(dir.string(), options);
  for (const test::FixtureCase& c : folder.cases) {
    const cv::Mat bgr = cv::imread((dir / (c.name + ".png")).string(), cv::IMREAD_COLOR);
    const NpyArray expected = readNpy((dir / (c.name + ".align_corners.npy")).string());
    const NpyArray other = readNpy((dir / (c.name + ".npy")).string());
    const FeatureGrid grid = backbone->extract({bgr}, {c.width, c.height}).front();
    ASSERT_EQ(grid.data.size(), expected.data.size()) << c.name;
    const float error = test::maxAbsDifference(grid.data, expected.data);
    std::cout << "[ fixture  ] cradiov3_b16/" << c.name << " align-corners f32 max |diff| = " << error << "\n";
    EXPECT_LE(error, 1e-4f) << c.name;
    EXPECT_GT(test::maxAbsDifference(grid.data, other.data), 0.1f) << c.name << ": the option changed nothing";
  }
}

// G = 4 table, grid 2 x 1: S = 2, both axes resized 4 -> 2, then column 0 kept. align_corners false samples
// source 0.5 and 2.5 (the means of neighbours); true samples 0 and 3 (the corners).
TEST(CRadio, CpeResizesToTheLongerSideThenCropsTopLeft) {
  std::vector<float> table(16);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) table[static_cast<size_t>(y * 4 + x)] = static_cast<float>(10 * y + x);
  const std::vector<float> half = resizePositionGrid(table.data(), 4, 1, 2, 1, PositionResize::CpeBilinear);
  ASSERT_EQ(half.size(), 2u);
  EXPECT_FLOAT_EQ(half[0], 5.0f + 0.5f);   // rows 0-1, columns 0-1
  EXPECT_FLOAT_EQ(half[1], 25.0f + 0.5f);  // rows 2-3, columns 0-1
  const std::vector<float> corners =
      resizePositionGrid(table.data(), 4, 1, 2, 1, PositionResize::CpeBilinearAlignCorners);
  EXPECT_FLOAT_EQ(corners[0], 0.0f);
  EXPECT_FLOAT_EQ(corners[1], 30.0f);
  // Enlarging (S > G) clamps the upper tap at the border: 4 -> 8, last output samples source 3.25 -> 3.
  const std::vector<float> big = resizePositionGrid(table.data(), 4, 1, 8, 8, PositionResize::CpeBilinear);
  EXPECT_FLOAT_EQ(big[63], 33.0f);
  EXPECT_FLOAT_EQ(big[0], 0.0f);
}

}  // namespace
}  // namespace artvs
