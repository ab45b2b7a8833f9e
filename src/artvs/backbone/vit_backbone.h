#pragma once
// The ViT engine behind the Backbone interface: preprocessing (preprocess.h) + ViTModel.
#include <memory>
#include <string>

#include "artvs/backbone/backbone.h"
#include "artvs/engine/vit_model.h"

namespace artvs {

class ViTBackbone : public Backbone {
 public:
  // From tensors in memory (no file needed: benchmarks, tests).
  ViTBackbone(const ViTConfig& config, const ViTWeights& weights, const BackboneOptions& options, std::string name);

  std::string name() const override { return name_; }
  int patchSize() const override { return model_.config().patch_size; }
  int nativeSize() const override { return model_.config().native_size; }
  int tokenDim() const override { return model_.config().hidden_size; }
  std::vector<FeatureGrid> extract(const std::vector<cv::Mat>& images, cv::Size input) override;
  size_t workspaceBytes() const override { return model_.workspaceBytes(); }

  ViTModel& model() { return model_; }

 private:
  std::string name_;
  ViTModel model_;
};

// The position-embedding resize an option selects for `config` ("hf" unless set); an Error where it does not apply.
PosInterp resolvePosInterp(const ViTConfig& config, const BackboneOptions& options);

// Loads a checkpoint folder (or config.json / model.safetensors path).
std::unique_ptr<ViTBackbone> openViTBackbone(const std::string& path, const BackboneOptions& options);

}  // namespace artvs
