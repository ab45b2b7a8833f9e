#pragma once
// A Hugging Face ViT checkpoint on disk: a folder with config.json + model.safetensors, or a path to either file.
#include <string>

#include "artvs/engine/safetensors.h"
#include "artvs/engine/vit_config.h"
#include "artvs/engine/vit_weights.h"

namespace artvs {

struct CheckpointPaths {
  std::string config;   // config.json
  std::string weights;  // model.safetensors
  std::string name;     // the folder name, used as the backbone's name
};

// Resolves a folder or a path to config.json / model.safetensors into both files; missing files are Errors.
CheckpointPaths resolveCheckpoint(const std::string& path);

struct ViTCheckpoint {
  CheckpointPaths paths;
  ViTConfig config;
  ViTWeights weights;
  TensorDtype dtype = TensorDtype::F32;  // storage dtype of the tensors
};

ViTCheckpoint loadViTCheckpoint(const std::string& path);

}  // namespace artvs
