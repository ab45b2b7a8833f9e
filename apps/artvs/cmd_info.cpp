// artvs info: the architecture of a ViT checkpoint, read from config.json and the safetensors header.
#include <iostream>
#include <sstream>

#include "artvs/engine/vit_checkpoint.h"
#include "artvs/engine/vit_model.h"
#include "commands.h"

namespace artvs::cli {

namespace {

std::string positionText(const ViTConfig& k) {
  if (!k.learnedPositions()) return "RoPE (theta " + (std::ostringstream() << k.rope_theta).str() + ")";
  const std::string grid = std::to_string(k.positionGrid()) + " x " + std::to_string(k.positionGrid());
  switch (k.variant) {
    case ViTVariant::CRadioV3: return "CPE " + grid + " (bilinear to the longer side, top-left crop)";
    case ViTVariant::Dinov2WithRegisters: return "learned " + grid + " (antialiased bicubic resize)";
    default: return "learned " + grid + " (bicubic resize)";
  }
}

void printInfo(const std::string& model) {
  const ViTCheckpoint c = loadViTCheckpoint(model);
  const ViTConfig& k = c.config;
  std::cout << "checkpoint:      " << c.paths.name << " (" << c.paths.weights << ")\n"
            << "type:            " << variantName(k.variant) << "\n"
            << "layers:          " << k.num_layers << "\n"
            << "width:           " << k.hidden_size << " (MLP " << k.mlp_hidden << ")\n"
            << "heads:           " << k.num_heads << " (head dim " << k.headDim() << ")\n"
            << "patch:           " << k.patch_size << "\n"
            << "prefix tokens:   " << k.num_cls_tokens << " CLS + " << k.num_registers << " registers\n"
            << "position:        " << positionText(k) << "\n"
            << "final norm:      " << (k.final_norm ? "yes" : "no") << "\n"
            << "native size:     " << k.native_size << " x " << k.native_size << "\n"
            << "layer norm eps:  " << k.layer_norm_eps << "\n"
            << "dtype:           " << dtypeName(c.dtype) << "\n"
            << "parameters:      " << parameterCount(k) << "\n";
  // The scratch memory a pass keeps (ViTWorkspace), measured by one pass at the native size on a blank image.
  ViTModel m(k, c.weights, Precision::F32, PosInterp::Hf, 0);
  const std::vector<float> blank(static_cast<size_t>(3) * k.native_size * k.native_size, 0.0f);
  m.forward({blank.data()}, k.native_size, k.native_size);
  std::cout << "workspace:       " << m.workspaceBytes() / 1024 << " KiB per thread-pass at " << k.native_size << " x "
            << k.native_size << " (f32)\n";
}

}  // namespace

void addInfoCommand(CLI::App& app) {
  auto model = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand("info", "architecture of a ViT checkpoint");
  cmd->add_option("--model", *model, "checkpoint folder (config.json + model.safetensors) or either file")->required();
  cmd->callback([model] { printInfo(*model); });
}

}  // namespace artvs::cli
