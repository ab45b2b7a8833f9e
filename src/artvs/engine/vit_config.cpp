#include "artvs/engine/vit_config.h"

#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& label, const std::string& what) { throw Error(label + ": " + what); }

int requireInt(const json& j, const char* key, const std::string& label) {
  if (!j.contains(key)) fail(label, std::string("missing required field \"") + key + "\"");
  const json& v = j[key];
  if (!v.is_number_integer() || v.get<int64_t>() <= 0 || v.get<int64_t>() > 1'000'000)
    fail(label, std::string("field \"") + key + "\" must be a positive integer");
  return v.get<int>();
}

int optionalInt(const json& j, const char* key, int fallback, const std::string& label, bool allow_zero = false) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  const json& v = j[key];
  if (!v.is_number_integer() || v.get<int64_t>() < (allow_zero ? 0 : 1) || v.get<int64_t>() > 1'000'000)
    fail(label,
         std::string("field \"") + key + "\" must be a " + (allow_zero ? "non-negative" : "positive") + " integer");
  return v.get<int>();
}

double requirePositive(const json& j, const char* key, const std::string& label) {
  if (!j.contains(key)) fail(label, std::string("missing required field \"") + key + "\"");
  const json& v = j[key];
  if (!v.is_number() || !(v.get<double>() > 0))
    fail(label, std::string("field \"") + key + "\" must be a positive number");
  return v.get<double>();
}

bool optionalBool(const json& j, const char* key, bool fallback, const std::string& label) {
  if (!j.contains(key) || j[key].is_null()) return fallback;
  if (!j[key].is_boolean()) fail(label, std::string("field \"") + key + "\" must be true or false");
  return j[key].get<bool>();
}

}  // namespace

const char* variantName(ViTVariant variant) {
  switch (variant) {
    case ViTVariant::Dinov2: return "dinov2";
    case ViTVariant::Dinov2WithRegisters: return "dinov2_with_registers";
    case ViTVariant::Dinov3: return "dinov3_vit";
    case ViTVariant::CRadioV3: return "radio";
  }
  return "?";
}

namespace {

bool isRadioConfig(const json& j) {
  return !j.contains("model_type") && j.contains("architectures") && j["architectures"] == json::array({"RADIOModel"});
}

// C-RADIOv3 (BACKBONES.md "C-RADIOv3-B numerics"): the sizes follow from args.model (a timm constructor) and
// args.model_kwargs; the prefix from the teachers. Everything the engine does not compute is refused by name.
ViTConfig parseRadioConfig(const json& j, const std::string& label) {
  for (const char* key : {"vitdet_window_size", "feature_normalizer_config"})
    if (j.contains(key) && !j[key].is_null())
      fail(label, std::string("\"") + key + "\" is set: not supported (the engine runs the plain C-RADIOv3 ViT)");
  if (j.contains("adaptor_names") && !j["adaptor_names"].is_null() &&
      !(j["adaptor_names"].is_array() && j["adaptor_names"].empty()))
    fail(label, "\"adaptor_names\" is set: adaptors are not supported (only the backbone's spatial features)");
  if (!j.contains("args") || !j["args"].is_object()) fail(label, "missing \"args\" (C-RADIOv3 model arguments)");
  const json& a = j["args"];
  const std::string model = a.contains("model") && a["model"].is_string() ? a["model"].get<std::string>() : "";
  if (model != "vit_base_patch16_v2_224")
    fail(label, "args.model \"" + model + "\" is not supported (supported: vit_base_patch16_v2_224, C-RADIOv3-B)");
  ViTConfig c = cradioV3BaseConfig();
  if (a.contains("model_kwargs") && !a["model_kwargs"].is_null()) {
    if (!a["model_kwargs"].is_object()) fail(label, "args.model_kwargs must be an object");
    for (const auto& [key, value] : a["model_kwargs"].items()) {
      if (key == "depth") c.num_layers = requireInt(a["model_kwargs"], "depth", label);
      else if (!key.ends_with("drop_rate"))  // dropout rates do nothing at inference
        fail(label, "args.model_kwargs." + key + " is not supported (only depth and dropout rates)");
    }
  }
  c.patch_size = requireInt(j, "patch_size", label);
  if (c.patch_size != 16) fail(label, "patch_size must be 16 for vit_base_patch16_v2_224");
  c.image_size = requireInt(a, "cpe_max_size", label);
  if (c.image_size % c.patch_size != 0) fail(label, "args.cpe_max_size is not a multiple of patch_size");
  if (optionalBool(a, "model_norm", false, label))
    fail(label, "args.model_norm = true is not supported (C-RADIOv3 features have no final norm)");
  if (!a.contains("teachers") || !a["teachers"].is_array() || a["teachers"].empty())
    fail(label, "args.teachers must be a non-empty list");
  std::vector<std::string> names;
  c.num_summary = 0;
  for (const json& t : a["teachers"]) {
    if (!t.is_object() || !t.contains("name") || !t["name"].is_string())
      fail(label, "every entry of args.teachers needs a \"name\"");
    const std::string name = t["name"].get<std::string>();
    if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
    if (optionalBool(t, "use_summary", true, label)) ++c.num_summary;
  }
  c.num_cls_tokens = optionalBool(a, "cls_token_per_teacher", true, label) ? static_cast<int>(names.size()) : 1;
  const int multiple = optionalInt(a, "register_multiple", 0, label);
  c.num_registers = optionalInt(a, "cpe_num_registers", -1, label, true);
  if (c.num_registers < 0) c.num_registers = multiple > 0 ? multiple - c.num_cls_tokens % multiple : 0;
  c.native_size = optionalInt(j, "artvs_native_size", 256, label);
  if (c.native_size % c.patch_size != 0) fail(label, "artvs_native_size is not a multiple of patch_size");
  return c;
}

}  // namespace

ViTConfig parseViTConfig(const std::string& json_text, const std::string& label) {
  const json j = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) fail(label, "not valid JSON");
  if (!j.is_object()) fail(label, "not a JSON object");
  if (isRadioConfig(j)) return parseRadioConfig(j, label);
  if (!j.contains("model_type") || !j["model_type"].is_string())
    fail(label, "missing \"model_type\" (and not a C-RADIOv3 config: architectures is not [\"RADIOModel\"])");
  const std::string type = j["model_type"].get<std::string>();

  ViTConfig c;
  if (type == "dinov2") c.variant = ViTVariant::Dinov2;
  else if (type == "dinov2_with_registers") c.variant = ViTVariant::Dinov2WithRegisters;
  else if (type == "dinov3_vit") c.variant = ViTVariant::Dinov3;
  else fail(label, "unsupported model_type \"" + type + "\" (supported: dinov2, dinov2_with_registers, dinov3_vit)");

  c.hidden_size = requireInt(j, "hidden_size", label);
  c.num_heads = requireInt(j, "num_attention_heads", label);
  c.num_layers = requireInt(j, "num_hidden_layers", label);
  c.patch_size = requireInt(j, "patch_size", label);
  c.layer_norm_eps = requirePositive(j, "layer_norm_eps", label);
  if (c.hidden_size % c.num_heads != 0) fail(label, "hidden_size is not a multiple of num_attention_heads");
  if (c.headDim() > 512) fail(label, "head dimension above 512 is not supported");
  if (optionalInt(j, "num_channels", 3, label) != 3) fail(label, "only num_channels = 3 is supported");
  if (j.contains("hidden_act") && j["hidden_act"] != "gelu")
    fail(label, "only hidden_act \"gelu\" (exact erf GELU) is supported");
  if (optionalBool(j, "use_swiglu_ffn", false, label)) fail(label, "use_swiglu_ffn = true is not supported");
  if (optionalBool(j, "use_gated_mlp", false, label)) fail(label, "use_gated_mlp = true is not supported");

  if (c.variant == ViTVariant::Dinov3) {
    c.num_registers = optionalInt(j, "num_register_tokens", 0, label, true);
    c.mlp_hidden = requireInt(j, "intermediate_size", label);
    c.rope_theta = requirePositive(j, "rope_theta", label);
    c.image_size = optionalInt(j, "image_size", 224, label);
    c.query_bias = optionalBool(j, "query_bias", true, label);
    c.key_bias = optionalBool(j, "key_bias", false, label);
    c.value_bias = optionalBool(j, "value_bias", true, label);
    c.proj_bias = optionalBool(j, "proj_bias", true, label);
    c.mlp_bias = optionalBool(j, "mlp_bias", true, label);
    if (c.headDim() % 4 != 0) fail(label, "RoPE needs a head dimension that is a multiple of 4");
    c.native_size = 256;
  } else {
    c.num_registers = c.variant == ViTVariant::Dinov2WithRegisters ? requireInt(j, "num_register_tokens", label) : 0;
    if (c.variant == ViTVariant::Dinov2 && optionalInt(j, "num_register_tokens", 0, label, true) != 0)
      fail(label, "model_type \"dinov2\" has no register tokens (use dinov2_with_registers)");
    const int ratio = optionalInt(j, "mlp_ratio", 4, label);
    c.mlp_hidden = c.hidden_size * ratio;
    c.image_size = requireInt(j, "image_size", label);
    if (c.image_size % c.patch_size != 0) fail(label, "image_size is not a multiple of patch_size");
    const bool qkv = optionalBool(j, "qkv_bias", true, label);
    c.query_bias = c.key_bias = c.value_bias = qkv;
    c.native_size = 224;
  }
  c.native_size = optionalInt(j, "artvs_native_size", c.native_size, label);
  if (c.native_size % c.patch_size != 0) fail(label, "artvs_native_size is not a multiple of patch_size");
  return c;
}

ViTConfig loadViTConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot open config file: " + path);
  std::stringstream text;
  text << in.rdbuf();
  return parseViTConfig(text.str(), path);
}

ViTConfig dinov2SmallConfig() {
  ViTConfig c;
  c.variant = ViTVariant::Dinov2;
  c.hidden_size = 384;
  c.num_heads = 6;
  c.num_layers = 12;
  c.mlp_hidden = 1536;
  c.patch_size = 14;
  c.image_size = 518;
  c.native_size = 224;
  c.layer_norm_eps = 1e-6;
  return c;
}

ViTConfig dinov3SmallConfig() {
  ViTConfig c;
  c.variant = ViTVariant::Dinov3;
  c.hidden_size = 384;
  c.num_heads = 6;
  c.num_layers = 12;
  c.mlp_hidden = 1536;
  c.patch_size = 16;
  c.num_registers = 4;
  c.image_size = 224;
  c.native_size = 256;
  c.layer_norm_eps = 1e-5;
  c.rope_theta = 100;
  c.key_bias = false;
  return c;
}

ViTConfig cradioV3BaseConfig() {
  ViTConfig c;
  c.variant = ViTVariant::CRadioV3;
  c.hidden_size = 768;
  c.num_heads = 12;
  c.num_layers = 12;
  c.mlp_hidden = 3072;
  c.patch_size = 16;
  c.num_cls_tokens = 4;  // clip, siglip2-g, dino_v2, sam
  c.num_registers = 4;
  c.num_summary = 3;
  c.image_size = 2048;  // cpe_max_size
  c.native_size = 256;
  c.layer_norm_eps = 1e-6;  // timm's LayerNorm default; the config does not carry it
  c.patch_bias = false;
  c.final_norm = false;
  return c;
}

}  // namespace artvs
