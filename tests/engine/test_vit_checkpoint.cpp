// Checkpoint folders: config.json parsing, missing / extra / mis-shaped tensors, path resolution, and a tiny model
// that runs end to end without the shared fixtures.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "artvs/backbone/backbone.h"
#include "artvs/backbone/vit_backbone.h"
#include "artvs/core/error.h"
#include "artvs/engine/vit_checkpoint.h"
#include "artvs/engine/vit_config.h"
#include "checkpoint_writer.h"

namespace artvs {
namespace {

using test::configError;
using test::loadError;

TEST(VitConfig, ReadsSizesAndEpsFromTheFile) {
  const ViTConfig c = parseViTConfig(test::tinyDinov2Config().dump(), "config.json");
  EXPECT_EQ(c.variant, ViTVariant::Dinov2);
  EXPECT_EQ(c.hidden_size, 8);
  EXPECT_EQ(c.mlp_hidden, 32);
  EXPECT_EQ(c.positionGrid(), 2);
  EXPECT_DOUBLE_EQ(c.layer_norm_eps, 1e-6);
  EXPECT_EQ(c.native_size, 224);
  nlohmann::json v3 = {{"model_type", "dinov3_vit"}, {"hidden_size", 384},        {"num_attention_heads", 6},
                       {"num_hidden_layers", 12},    {"intermediate_size", 1536}, {"patch_size", 16},
                       {"num_register_tokens", 4},   {"rope_theta", 100.0},       {"layer_norm_eps", 1e-5}};
  const ViTConfig d3 = parseViTConfig(v3.dump(), "config.json");
  EXPECT_EQ(d3.native_size, 256);
  EXPECT_EQ(d3.prefixTokens(), 5);
  EXPECT_FALSE(d3.key_bias);
  v3["artvs_native_size"] = 320;
  EXPECT_EQ(parseViTConfig(v3.dump(), "config.json").native_size, 320);
}

TEST(VitConfig, RejectsWhatItCannotRun) {
  nlohmann::json c = test::tinyDinov2Config();
  c["model_type"] = "vit_mae";
  EXPECT_NE(configError(c).find("unsupported model_type \"vit_mae\""), std::string::npos);
  c = test::tinyDinov2Config();
  c.erase("layer_norm_eps");
  EXPECT_NE(configError(c).find("missing required field \"layer_norm_eps\""), std::string::npos);
  c = test::tinyDinov2Config();
  c["use_swiglu_ffn"] = true;
  EXPECT_NE(configError(c).find("use_swiglu_ffn"), std::string::npos);
  c = test::tinyDinov2Config();
  c["hidden_act"] = "gelu_pytorch_tanh";
  EXPECT_NE(configError(c).find("hidden_act"), std::string::npos);
  c = test::tinyDinov2Config();
  c["num_attention_heads"] = 3;
  EXPECT_NE(configError(c).find("not a multiple of num_attention_heads"), std::string::npos);
  EXPECT_NE(configError(nlohmann::json::array()).find("not a JSON object"), std::string::npos);
  EXPECT_THROW(parseViTConfig("{", "config.json"), Error);
}

class VitCheckpointFolder : public ::testing::Test {
 protected:
  std::filesystem::path dir = test::freshTempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
};

TEST_F(VitCheckpointFolder, MissingTensor) {
  auto tensors = test::tinyDinov2Tensors();
  tensors.erase(std::remove_if(tensors.begin(), tensors.end(),
                               [](const test::RawTensor& t) { return t.name == "encoder.layer.0.mlp.fc1.weight"; }),
                tensors.end());
  test::writeCheckpoint(dir, test::tinyDinov2Config(), tensors);
  const std::string msg = loadError(dir);
  EXPECT_NE(msg.find("tensor 'encoder.layer.0.mlp.fc1.weight' is missing"), std::string::npos) << msg;
}

TEST_F(VitCheckpointFolder, MisShapedTensor) {
  auto tensors = test::tinyDinov2Tensors();
  for (auto& t : tensors)
    if (t.name == "embeddings.position_embeddings") t = test::f32Tensor(t.name, {1, 10, 4});
  test::writeCheckpoint(dir, test::tinyDinov2Config(), tensors);
  const std::string msg = loadError(dir);
  EXPECT_NE(
      msg.find(
          "tensor 'embeddings.position_embeddings' has shape [1, 10, 4], expected [1, 5, 8] for model_type dinov2"),
      std::string::npos)
      << msg;
}

TEST_F(VitCheckpointFolder, ExtraTensor) {
  auto tensors = test::tinyDinov2Tensors();
  tensors.push_back(test::f32Tensor("encoder.layer.1.norm1.weight", {8}));
  test::writeCheckpoint(dir, test::tinyDinov2Config(), tensors);
  const std::string msg = loadError(dir);
  EXPECT_NE(msg.find("unexpected tensor 'encoder.layer.1.norm1.weight'"), std::string::npos) << msg;
}

TEST_F(VitCheckpointFolder, WrongModelType) {
  // A DINOv2 file declared as DINOv3: the DINOv3 names are missing.
  nlohmann::json config = test::tinyDinov2Config();
  config["model_type"] = "dinov3_vit";
  config["intermediate_size"] = 32;
  config["rope_theta"] = 100.0;
  test::writeCheckpoint(dir, config, test::tinyDinov2Tensors());
  std::string msg = loadError(dir);
  EXPECT_NE(msg.find("for model_type dinov3_vit"), std::string::npos) << msg;
  config["model_type"] = "clip_vision_model";
  test::writeCheckpoint(dir, config, test::tinyDinov2Tensors());
  msg = loadError(dir);
  EXPECT_NE(msg.find("unsupported model_type \"clip_vision_model\""), std::string::npos) << msg;
}

TEST_F(VitCheckpointFolder, MalformedWeightsFileIsNamed) {
  test::writeCheckpoint(dir, test::tinyDinov2Config(), test::tinyDinov2Tensors());
  test::writeFile(dir / "model.safetensors", "short");
  const std::string msg = loadError(dir);
  EXPECT_NE(msg.find("model.safetensors"), std::string::npos) << msg;
  EXPECT_NE(msg.find("too short"), std::string::npos) << msg;
}

TEST_F(VitCheckpointFolder, MissingFilesAreNamed) {
  EXPECT_NE(loadError(dir).find("config.json"), std::string::npos);
  EXPECT_NE(loadError(dir / "nothing").find("checkpoint not found"), std::string::npos);
}

TEST_F(VitCheckpointFolder, TinyModelRunsFromFolderOrEitherFile) {
  test::writeCheckpoint(dir, test::tinyDinov2Config(), test::tinyDinov2Tensors());
  const cv::Mat image(6, 8, CV_8UC3, cv::Scalar(10, 120, 250));
  for (const auto& path : {dir, dir / "config.json", dir / "model.safetensors"}) {
    auto backbone = openBackbone(path.string());
    EXPECT_EQ(backbone->patchSize(), 2);
    EXPECT_EQ(backbone->tokenDim(), 8);
    const FeatureGrid grid = backbone->extract({image}, {8, 6}).front();
    EXPECT_EQ(grid.rows, 3);
    EXPECT_EQ(grid.cols, 4);
    for (const float x : grid.data) EXPECT_TRUE(std::isfinite(x));
  }
  auto backbone = openBackbone(dir.string());
  EXPECT_THROW(backbone->extract({image}, {7, 6}), Error);  // not a multiple of the patch size
}

TEST_F(VitCheckpointFolder, BareNameIsLookedUpInWeightsDir) {
  test::writeCheckpoint(dir / "tiny-model", test::tinyDinov2Config(), test::tinyDinov2Tensors());
  ::setenv("ARTVS_WEIGHTS_DIR", dir.c_str(), 1);
  EXPECT_EQ(openBackbone("tiny-model")->name(), "tiny-model");
  try {
    openBackbone("dinov3_vits16");
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ARTVS_WEIGHTS_DIR"), std::string::npos) << e.what();
  }
  ::unsetenv("ARTVS_WEIGHTS_DIR");
  EXPECT_THROW(openBackbone("tiny-model"), Error);
}

TEST_F(VitCheckpointFolder, OfficialInterpolationOnlyForDinov2) {
  nlohmann::json config = test::tinyDinov2Config();
  config["model_type"] = "dinov2_with_registers";
  config["num_register_tokens"] = 1;
  auto tensors = test::tinyDinov2Tensors();
  tensors.push_back(test::f32Tensor("embeddings.register_tokens", {1, 1, 8}));
  test::writeCheckpoint(dir, config, tensors);
  BackboneOptions options;
  options.pos_interp = PosInterp::Official;
  EXPECT_THROW(openBackbone(dir.string(), options), Error);
  options.pos_interp = PosInterp::Hf;
  EXPECT_EQ(
      openBackbone(dir.string(), options)->extract({cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))}, {4, 4})[0].count(),
      4);
}

}  // namespace
}  // namespace artvs
