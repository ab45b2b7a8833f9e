#pragma once
// Writes small synthetic safetensors files and checkpoint folders for the loader tests, and reads back the errors.
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "artvs/core/error.h"
#include "artvs/engine/vit_checkpoint.h"
#include "artvs/engine/vit_config.h"

namespace artvs::test {

struct RawTensor {
  std::string name, dtype;
  std::vector<int64_t> shape;
  std::vector<uint8_t> bytes;
};

inline RawTensor f32Tensor(const std::string& name, std::vector<int64_t> shape, float fill = 0.5f) {
  size_t n = 1;
  for (const int64_t d : shape) n *= static_cast<size_t>(d);
  RawTensor t{name, "F32", std::move(shape), std::vector<uint8_t>(n * 4)};
  for (size_t i = 0; i < n; ++i) {
    const float v = fill * static_cast<float>((i % 7) + 1) / 7.0f;
    std::memcpy(t.bytes.data() + 4 * i, &v, 4);
  }
  return t;
}

// A raw container from a header text and data bytes (for hand-made malformed headers).
inline std::string withHeader(const std::string& header, const std::string& data) {
  std::string out(8, '\0');
  uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[static_cast<size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xff);
  return out + header + data;
}

// The file bytes of a safetensors container, tensors laid out back to back in the given order.
inline std::string safetensorsBytes(const std::vector<RawTensor>& tensors) {
  nlohmann::json header = nlohmann::json::object();
  header["__metadata__"] = {{"format", "pt"}};
  std::string data;
  for (const RawTensor& t : tensors) {
    header[t.name] = {
        {"dtype", t.dtype}, {"shape", t.shape}, {"data_offsets", {data.size(), data.size() + t.bytes.size()}}};
    data.append(reinterpret_cast<const char*>(t.bytes.data()), t.bytes.size());
  }
  return withHeader(header.dump(), data);
}

inline void writeFile(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A tiny DINOv2 (D 8, 2 heads, 1 layer, patch 2, learned 2 x 2 position grid): config.json and tensors.
inline nlohmann::json tinyDinov2Config() {
  return {{"model_type", "dinov2"}, {"hidden_size", 8}, {"num_attention_heads", 2}, {"num_hidden_layers", 1},
          {"mlp_ratio", 4},         {"patch_size", 2},  {"image_size", 4},          {"num_channels", 3},
          {"layer_norm_eps", 1e-6}, {"qkv_bias", true}, {"hidden_act", "gelu"}};
}

inline std::vector<RawTensor> tinyDinov2Tensors() {
  std::vector<RawTensor> t = {
      f32Tensor("embeddings.cls_token", {1, 1, 8}),
      f32Tensor("embeddings.mask_token", {1, 8}),
      f32Tensor("embeddings.position_embeddings", {1, 5, 8}),
      f32Tensor("embeddings.patch_embeddings.projection.weight", {8, 3, 2, 2}, 0.1f),
      f32Tensor("embeddings.patch_embeddings.projection.bias", {8}),
      f32Tensor("layernorm.weight", {8}, 1.0f),
      f32Tensor("layernorm.bias", {8}),
  };
  const std::string L = "encoder.layer.0.";
  for (const char* n : {"norm1.weight", "norm1.bias", "norm2.weight", "norm2.bias", "layer_scale1.lambda1",
                        "layer_scale2.lambda1", "attention.attention.query.bias", "attention.attention.key.bias",
                        "attention.attention.value.bias", "attention.output.dense.bias", "mlp.fc2.bias"})
    t.push_back(f32Tensor(L + n, {8}));
  for (const char* n : {"attention.attention.query.weight", "attention.attention.key.weight",
                        "attention.attention.value.weight", "attention.output.dense.weight"})
    t.push_back(f32Tensor(L + n, {8, 8}, 0.2f));
  t.push_back(f32Tensor(L + "mlp.fc1.weight", {32, 8}, 0.1f));
  t.push_back(f32Tensor(L + "mlp.fc1.bias", {32}));
  t.push_back(f32Tensor(L + "mlp.fc2.weight", {8, 32}, 0.1f));
  return t;
}

inline void writeCheckpoint(const std::filesystem::path& dir, const nlohmann::json& config,
                            const std::vector<RawTensor>& tensors) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "config.json") << config.dump(2);
  writeFile(dir / "model.safetensors", safetensorsBytes(tensors));
}

// A fresh empty folder under the system temp dir, named after the running test.
inline std::filesystem::path freshTempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_engine_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The message of the artvs::Error that loading a checkpoint folder raises, or "" when it loads.
inline std::string loadError(const std::filesystem::path& dir) {
  try {
    loadViTCheckpoint(dir.string());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The same for parsing a config.json text.
inline std::string configError(const nlohmann::json& config) {
  try {
    parseViTConfig(config.dump(), "config.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace artvs::test
