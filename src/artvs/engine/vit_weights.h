#pragma once
// The tensors of a ViT checkpoint in float32, PyTorch layout (Linear weights [out, in]), looked up by their Hugging
// Face names once at load (BACKBONES.md "Keys"). Missing, extra or mis-shaped tensors are artvs::Errors.
#include <cstdint>
#include <vector>

#include "artvs/engine/safetensors.h"
#include "artvs/engine/vit_config.h"

namespace artvs {

struct ViTLayerWeights {
  std::vector<float> norm1_w, norm1_b, norm2_w, norm2_b;
  std::vector<float> q_w, q_b, k_w, k_b, v_w, v_b;  // absent biases are stored as zeros
  std::vector<float> qkv_w, qkv_b;  // C-RADIOv3 stores [q | k | v] fused; split into q, k, v at load, then emptied
  std::vector<float> o_w, o_b;
  std::vector<float> ls1, ls2;  // LayerScale lambdas
  std::vector<float> fc1_w, fc1_b, fc2_w, fc2_b;
};

struct ViTWeights {
  std::vector<float> cls_token;            // [C, D] (C = 1 but for C-RADIOv3)
  std::vector<float> register_tokens;      // [R, D]
  std::vector<float> position_embeddings;  // DINOv2: [1 + G*G, D] (CLS row first); C-RADIOv3: [G*G, D]
  std::vector<float> patch_w, patch_b;     // [D, 3, p, p] (or [D, 3 p p], the same order), [D]
  std::vector<ViTLayerWeights> layers;
  std::vector<float> norm_w, norm_b;  // final LayerNorm (empty without one)
  // Input normalisation of RGB in [0, 1]: ImageNet's for DINO, the checkpoint's conditioner (CLIP) for C-RADIOv3.
  std::vector<float> input_mean, input_std;  // [3]
};

// Loads and checks every tensor against `config`; `dtype` receives the checkpoint's (common) storage dtype.
ViTWeights loadViTWeights(const SafetensorsFile& file, const ViTConfig& config, TensorDtype* dtype = nullptr);

// Random weights of the right shapes and trained-like magnitudes (benchmarks, tests that need no file).
ViTWeights randomViTWeights(const ViTConfig& config, uint64_t seed);

// Number of parameters the checkpoint holds for `config` (mask token included, as in the file).
size_t parameterCount(const ViTConfig& config);

}  // namespace artvs
