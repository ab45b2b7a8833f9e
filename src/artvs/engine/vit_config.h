#pragma once
// Hyper-parameters of a ViT checkpoint, read from its Hugging Face config.json (BACKBONES.md): never class defaults.
#include <string>

namespace artvs {

enum class ViTVariant { Dinov2, Dinov2WithRegisters, Dinov3, CRadioV3 };

// The config's model_type; "radio" for C-RADIOv3, whose config has none (it is recognised by its architectures).
const char* variantName(ViTVariant variant);

struct ViTConfig {
  ViTVariant variant = ViTVariant::Dinov2;
  int hidden_size = 0;  // D
  int num_heads = 0;
  int num_layers = 0;
  int mlp_hidden = 0;  // hidden width of the MLP (mlp_ratio x D or intermediate_size)
  int patch_size = 0;
  int num_cls_tokens = 1;  // C-RADIOv3: one per distinct teacher
  int num_registers = 0;
  int num_summary = 0;  // C-RADIOv3: teachers with a summary (length of summary_idxs)
  int image_size = 0;   // side the position table covers (DINOv2: 518 -> 37 x 37; C-RADIOv3: cpe_max_size)
  int native_size = 0;  // nativeSize(): 224 for DINOv2-S, 256 for DINOv3-S unless "artvs_native_size" says
  double layer_norm_eps = 0;
  double rope_theta = 0;  // DINOv3 only
  bool query_bias = true, key_bias = true, value_bias = true, proj_bias = true, mlp_bias = true;
  bool patch_bias = true;  // C-RADIOv3's patch Linear has none
  bool final_norm = true;  // C-RADIOv3 (args.model_norm false): features are the last block's tokens

  int headDim() const { return hidden_size / num_heads; }
  int prefixTokens() const { return num_cls_tokens + num_registers; }
  // A learned table added to the patch tokens (DINOv2: bicubic resize with a CLS row; C-RADIOv3: the CPE crop).
  bool learnedPositions() const { return variant != ViTVariant::Dinov3; }
  int positionGrid() const { return image_size / patch_size; }  // side of the learned position-embedding grid
};

// Parses config.json text; `label` names the file in error messages. Unknown model_type, missing required fields,
// inconsistent sizes and unsupported options (SwiGLU, gated MLP, non-GELU activations) are artvs::Errors.
ViTConfig parseViTConfig(const std::string& json_text, const std::string& label);
ViTConfig loadViTConfig(const std::string& path);

// The real ViT-S/14 and ViT-S/16 shapes (12 layers, D 384, 6 heads) for checkpoints built in memory (benchmarks).
ViTConfig dinov2SmallConfig();
ViTConfig dinov3SmallConfig();
// C-RADIOv3-B/16 as published (12 layers, D 768, 12 heads, 4 CLS + 4 registers, 128 x 128 CPE table).
ViTConfig cradioV3BaseConfig();

}  // namespace artvs
