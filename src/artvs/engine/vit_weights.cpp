#include "artvs/engine/vit_weights.h"

#include <cmath>
#include <functional>
#include <set>
#include <sstream>
#include <string>

#include "artvs/core/error.h"
#include "artvs/core/random.h"

namespace artvs {

namespace {

using Shape = std::vector<int64_t>;

std::string shapeText(const Shape& s) {
  std::ostringstream o;
  o << "[";
  for (size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << "]";
  return o.str();
}

// One expected tensor: its checkpoint name, shape and where it goes (nullptr: checked but unused, e.g. mask_token).
struct Slot {
  std::string name;
  Shape shape;
  std::vector<float>* target;
};

constexpr float kImagenetMean[3] = {0.485f, 0.456f, 0.406f}, kImagenetStd[3] = {0.229f, 0.224f, 0.225f};
constexpr float kClipMean[3] = {0.48145466f, 0.4578275f, 0.40821073f};
constexpr float kClipStd[3] = {0.26862954f, 0.26130258f, 0.27577711f};

// C-RADIOv3 (BACKBONES.md "Keys"): prefix radio_model., timm block names, LayerScale renamed `grandma`.
std::vector<Slot> expectedRadioTensors(const ViTConfig& c, ViTWeights& w) {
  const int64_t D = c.hidden_size, F = c.mlp_hidden, p = c.patch_size, G = c.positionGrid();
  const std::string R = "radio_model.", M = R + "model.";
  std::vector<Slot> s;
  s.push_back({R + "summary_idxs", {c.num_summary}, nullptr});
  s.push_back({R + "input_conditioner.norm_mean", {3, 1, 1}, &w.input_mean});
  s.push_back({R + "input_conditioner.norm_std", {3, 1, 1}, &w.input_std});
  s.push_back({M + "patch_generator.embedder.weight", {D, 3 * p * p}, &w.patch_w});
  s.push_back({M + "patch_generator.pos_embed", {1, G * G, D}, &w.position_embeddings});
  // CLS tokens then registers in one table; split by finishWeights.
  s.push_back({M + "patch_generator.cls_token.token", {c.prefixTokens(), D}, &w.cls_token});
  s.push_back({M + "reg_token", {1, c.num_registers, D}, nullptr});  // timm's own registers: never read
  w.layers.resize(c.num_layers);
  for (int i = 0; i < c.num_layers; ++i) {
    ViTLayerWeights& l = w.layers[i];
    const std::string L = M + "blocks." + std::to_string(i) + ".";
    s.push_back({L + "norm1.weight", {D}, &l.norm1_w});
    s.push_back({L + "norm1.bias", {D}, &l.norm1_b});
    s.push_back({L + "attn.qkv.weight", {3 * D, D}, &l.qkv_w});
    s.push_back({L + "attn.qkv.bias", {3 * D}, &l.qkv_b});
    s.push_back({L + "attn.proj.weight", {D, D}, &l.o_w});
    s.push_back({L + "attn.proj.bias", {D}, &l.o_b});
    s.push_back({L + "ls1.grandma", {D}, &l.ls1});
    s.push_back({L + "norm2.weight", {D}, &l.norm2_w});
    s.push_back({L + "norm2.bias", {D}, &l.norm2_b});
    s.push_back({L + "mlp.fc1.weight", {F, D}, &l.fc1_w});
    s.push_back({L + "mlp.fc1.bias", {F}, &l.fc1_b});
    s.push_back({L + "mlp.fc2.weight", {D, F}, &l.fc2_w});
    s.push_back({L + "mlp.fc2.bias", {D}, &l.fc2_b});
    s.push_back({L + "ls2.grandma", {D}, &l.ls2});
  }
  return s;
}

// The full list of tensors a checkpoint of `c` must hold, bound to the fields of `w`. Absent biases are not listed.
std::vector<Slot> expectedTensors(const ViTConfig& c, ViTWeights& w) {
  if (c.variant == ViTVariant::CRadioV3) return expectedRadioTensors(c, w);
  const int64_t D = c.hidden_size, F = c.mlp_hidden, p = c.patch_size;
  const bool v3 = c.variant == ViTVariant::Dinov3;
  std::vector<Slot> s;
  s.push_back({"embeddings.cls_token", {1, 1, D}, &w.cls_token});
  s.push_back({"embeddings.mask_token", v3 ? Shape{1, 1, D} : Shape{1, D}, nullptr});
  if (c.num_registers > 0) s.push_back({"embeddings.register_tokens", {1, c.num_registers, D}, &w.register_tokens});
  const std::string patch = v3 ? "embeddings.patch_embeddings." : "embeddings.patch_embeddings.projection.";
  s.push_back({patch + "weight", {D, 3, p, p}, &w.patch_w});
  s.push_back({patch + "bias", {D}, &w.patch_b});
  if (c.learnedPositions()) {
    const int64_t g = c.positionGrid();
    s.push_back({"embeddings.position_embeddings", {1, 1 + g * g, D}, &w.position_embeddings});
  }
  w.layers.resize(c.num_layers);
  for (int i = 0; i < c.num_layers; ++i) {
    ViTLayerWeights& l = w.layers[i];
    const std::string L = (v3 ? "layer." : "encoder.layer.") + std::to_string(i) + ".";
    const std::string A = v3 ? L + "attention." : L + "attention.attention.";
    const std::string q = v3 ? "q_proj" : "query", k = v3 ? "k_proj" : "key", v = v3 ? "v_proj" : "value";
    const std::string o = v3 ? L + "attention.o_proj." : L + "attention.output.dense.";
    const std::string up = v3 ? L + "mlp.up_proj." : L + "mlp.fc1.", down = v3 ? L + "mlp.down_proj." : L + "mlp.fc2.";
    s.push_back({L + "norm1.weight", {D}, &l.norm1_w});
    s.push_back({L + "norm1.bias", {D}, &l.norm1_b});
    s.push_back({A + q + ".weight", {D, D}, &l.q_w});
    if (c.query_bias) s.push_back({A + q + ".bias", {D}, &l.q_b});
    s.push_back({A + k + ".weight", {D, D}, &l.k_w});
    if (c.key_bias) s.push_back({A + k + ".bias", {D}, &l.k_b});
    s.push_back({A + v + ".weight", {D, D}, &l.v_w});
    if (c.value_bias) s.push_back({A + v + ".bias", {D}, &l.v_b});
    s.push_back({o + "weight", {D, D}, &l.o_w});
    if (c.proj_bias) s.push_back({o + "bias", {D}, &l.o_b});
    s.push_back({L + "layer_scale1.lambda1", {D}, &l.ls1});
    s.push_back({L + "norm2.weight", {D}, &l.norm2_w});
    s.push_back({L + "norm2.bias", {D}, &l.norm2_b});
    s.push_back({up + "weight", {F, D}, &l.fc1_w});
    if (c.mlp_bias) s.push_back({up + "bias", {F}, &l.fc1_b});
    s.push_back({down + "weight", {D, F}, &l.fc2_w});
    if (c.mlp_bias) s.push_back({down + "bias", {D}, &l.fc2_b});
    s.push_back({L + "layer_scale2.lambda1", {D}, &l.ls2});
  }
  const std::string norm = v3 ? "norm." : "layernorm.";
  s.push_back({norm + "weight", {D}, &w.norm_w});
  s.push_back({norm + "bias", {D}, &w.norm_b});
  return s;
}

// Brings every variant to one layout, so the forward pass has one code path: absent biases as zeros, fused qkv
// split, the C-RADIOv3 prefix table split into CLS tokens and registers, the input normalisation filled in.
void finishWeights(const ViTConfig& c, ViTWeights& w) {
  const size_t D = static_cast<size_t>(c.hidden_size);
  if (w.patch_b.empty()) w.patch_b.assign(D, 0.0f);
  if (c.variant == ViTVariant::CRadioV3) {
    w.register_tokens.assign(w.cls_token.begin() + static_cast<std::ptrdiff_t>(c.num_cls_tokens * D),
                             w.cls_token.end());
    w.cls_token.resize(c.num_cls_tokens * D);
  }
  if (w.input_mean.empty()) {
    w.input_mean.assign(kImagenetMean, kImagenetMean + 3);
    w.input_std.assign(kImagenetStd, kImagenetStd + 3);
  }
  for (ViTLayerWeights& l : w.layers) {
    if (!l.qkv_w.empty()) {
      const auto part = [&](const std::vector<float>& v, size_t i, size_t n) {
        return std::vector<float>(v.begin() + static_cast<std::ptrdiff_t>(i * n),
                                  v.begin() + static_cast<std::ptrdiff_t>((i + 1) * n));
      };
      l.q_w = part(l.qkv_w, 0, D * D), l.k_w = part(l.qkv_w, 1, D * D), l.v_w = part(l.qkv_w, 2, D * D);
      l.q_b = part(l.qkv_b, 0, D), l.k_b = part(l.qkv_b, 1, D), l.v_b = part(l.qkv_b, 2, D);
      l.qkv_w = {}, l.qkv_b = {};
    }
    for (std::vector<float>* b : {&l.q_b, &l.k_b, &l.v_b, &l.o_b, &l.fc2_b})
      if (b->empty()) b->assign(c.hidden_size, 0.0f);
    if (l.fc1_b.empty()) l.fc1_b.assign(c.mlp_hidden, 0.0f);
  }
}

}  // namespace

ViTWeights loadViTWeights(const SafetensorsFile& file, const ViTConfig& config, TensorDtype* dtype) {
  ViTWeights w;
  const std::vector<Slot> slots = expectedTensors(config, w);
  std::set<std::string> expected;
  for (const Slot& slot : slots) {
    expected.insert(slot.name);
    const auto it = file.tensors().find(slot.name);
    if (it == file.tensors().end())
      throw Error(file.path() + ": tensor '" + slot.name + "' is missing (expected for model_type " +
                  variantName(config.variant) + " with the sizes of config.json)");
    if (it->second.shape != slot.shape)
      throw Error(file.path() + ": tensor '" + slot.name + "' has shape " + shapeText(it->second.shape) +
                  ", expected " + shapeText(slot.shape) + " for model_type " + variantName(config.variant) +
                  " with the sizes of config.json");
    if (dtype && slot.target == &w.patch_w) *dtype = it->second.dtype;  // the weights' dtype, not an index's
    if (slot.target) *slot.target = file.readFloat(slot.name);
  }
  for (const auto& [name, info] : file.tensors()) {
    (void)info;
    if (!expected.count(name))
      throw Error(file.path() + ": unexpected tensor '" + name + "' (not part of model_type " +
                  variantName(config.variant) + " with the sizes of config.json)");
  }
  finishWeights(config, w);
  return w;
}

ViTWeights randomViTWeights(const ViTConfig& config, uint64_t seed) {
  ViTWeights w;
  std::vector<Slot> slots = expectedTensors(config, w);
  Rng rng(seed);
  for (Slot& slot : slots) {
    if (!slot.target) continue;
    if (slot.name.find("input_conditioner") != std::string::npos) {  // the published model's CLIP constants
      const bool mean = slot.name.ends_with("norm_mean");
      slot.target->assign(mean ? kClipMean : kClipStd, (mean ? kClipMean : kClipStd) + 3);
      continue;
    }
    size_t n = 1;
    for (const int64_t d : slot.shape) n *= static_cast<size_t>(d);
    slot.target->resize(n);
    // Magnitudes like a trained model: weights ~ N(0, 1/fan_in), norms near 1, LayerScale ~ 0.1, small biases.
    const bool is_norm_weight = slot.name.find("norm") != std::string::npos && slot.name.ends_with("weight");
    const bool is_scale =
        slot.name.find("lambda1") != std::string::npos || slot.name.find("grandma") != std::string::npos;
    const bool is_bias = slot.name.ends_with("bias");
    const double fan_in = slot.shape.size() >= 2 ? static_cast<double>(n / static_cast<size_t>(slot.shape[0])) : 1.0;
    for (float& x : *slot.target) {
      const double z = rng.normal();
      if (is_norm_weight) x = static_cast<float>(1.0 + 0.1 * z);
      else if (is_scale) x = static_cast<float>(0.1 + 0.02 * z);
      else if (is_bias) x = static_cast<float>(0.02 * z);
      else if (slot.shape.size() >= 2 && slot.shape[0] > 1) x = static_cast<float>(z / std::sqrt(fan_in));
      else x = static_cast<float>(0.5 * z);  // tokens and position embeddings
    }
  }
  finishWeights(config, w);
  return w;
}

size_t parameterCount(const ViTConfig& config) {
  ViTWeights w;
  size_t total = 0;
  for (const Slot& slot : expectedTensors(config, w)) {
    size_t n = 1;
    for (const int64_t d : slot.shape) n *= static_cast<size_t>(d);
    total += n;
  }
  return total;
}

}  // namespace artvs
