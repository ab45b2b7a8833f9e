#pragma once
// The Backbone interface: an image in, a dense grid of patch tokens out. Implemented by the ViT engine (DINOv2,
// DINOv3 from Hugging Face checkpoints) and by the built-in training-free backbone. Servoing code sees only this.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/core/feature_grid.h"
#include "artvs/engine/vit_options.h"

namespace artvs {

struct BackboneOptions {
  Precision precision = Precision::F32;
  std::optional<PosInterp> pos_interp;  // unset: the checkpoint's default ("hf" for Hugging Face checkpoints)
  int threads = 0;                      // 0: all cores
};

class Backbone {
 public:
  virtual ~Backbone() = default;
  virtual std::string name() const = 0;
  virtual int patchSize() const = 0;
  // Native input side S: the resolution the model was trained at (224 for DINOv2-S, 256 for DINOv3-S).
  virtual int nativeSize() const = 0;
  // Width D of one patch token (before binning).
  virtual int tokenDim() const = 0;

  // Bytes of the scratch memory the backbone keeps between calls (sized by the largest input so far); one call at a
  // time per backbone object.
  virtual size_t workspaceBytes() const { return 0; }
  // Keeps one workspace with `other`, which is never run at the same time as this one (ART-VS's coarse and tiled
  // backbones): true where the two kinds can share (the built-in backbones), false otherwise (nothing changes).
  virtual bool shareWorkspaceWith(Backbone& /*other*/) { return false; }

  // Patch tokens for a batch of 8-bit BGR images (OpenCV channel order, CV_8UC3). Each image is resized with an
  // antialiased filter to `input` (width x height, both multiples of patchSize()) unless it already has that size.
  // Returns one grid per image, (input.height / ps) x (input.width / ps) x D.
  virtual std::vector<FeatureGrid> extract(const std::vector<cv::Mat>& images, cv::Size input) = 0;

  // One image at the native size.
  FeatureGrid extract(const cv::Mat& image) {
    return extract(std::vector<cv::Mat>{image}, {nativeSize(), nativeSize()}).front();
  }
};

// "builtin" gives the training-free backbone, "builtin-centred" its variant with centred cell histograms
// (BuiltinBackboneParams::centre_cells); anything else is a checkpoint folder (config.json + model.safetensors)
// or a path to config.json / model.safetensors. Errors name the missing or malformed file.
std::unique_ptr<Backbone> openBackbone(const std::string& spec, const BackboneOptions& options = {});

}  // namespace artvs
