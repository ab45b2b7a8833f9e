#include "artvs/engine/vit_checkpoint.h"

#include <filesystem>

#include "artvs/core/error.h"

namespace artvs {

namespace fs = std::filesystem;

CheckpointPaths resolveCheckpoint(const std::string& path) {
  const fs::path p(path);
  std::error_code ec;
  if (!fs::exists(p, ec)) throw Error("checkpoint not found: " + path);
  fs::path folder = p;
  if (!fs::is_directory(p, ec)) {
    const std::string file = p.filename().string();
    if (file != "config.json" && file != "model.safetensors")
      throw Error("checkpoint path must be a folder, config.json or model.safetensors: " + path);
    folder = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  }
  CheckpointPaths out;
  out.config = (folder / "config.json").string();
  out.weights = (folder / "model.safetensors").string();
  for (const std::string& f : {out.config, out.weights})
    if (!fs::is_regular_file(f, ec)) throw Error("checkpoint file missing: " + f);
  out.name = fs::weakly_canonical(folder, ec).filename().string();
  if (out.name.empty()) out.name = folder.filename().string();
  return out;
}

ViTCheckpoint loadViTCheckpoint(const std::string& path) {
  ViTCheckpoint c;
  c.paths = resolveCheckpoint(path);
  c.config = loadViTConfig(c.paths.config);
  const SafetensorsFile file(c.paths.weights);
  c.weights = loadViTWeights(file, c.config, &c.dtype);
  return c;
}

}  // namespace artvs
