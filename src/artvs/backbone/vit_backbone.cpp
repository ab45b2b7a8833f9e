#include "artvs/backbone/vit_backbone.h"

#include "artvs/backbone/preprocess.h"
#include "artvs/core/error.h"
#include "artvs/engine/vit_checkpoint.h"

namespace artvs {

PosInterp resolvePosInterp(const ViTConfig& config, const BackboneOptions& options) {
  const PosInterp mode = options.pos_interp.value_or(PosInterp::Hf);
  if (mode == PosInterp::Official && config.variant != ViTVariant::Dinov2)
    throw Error(std::string("pos_interp \"official\" applies to model_type dinov2 only, not ") +
                variantName(config.variant));
  if (mode == PosInterp::AlignCorners && config.variant != ViTVariant::CRadioV3)
    throw Error(std::string("pos_interp \"align-corners\" applies to C-RADIOv3 only, not ") +
                variantName(config.variant));
  return mode;
}

ViTBackbone::ViTBackbone(const ViTConfig& config, const ViTWeights& weights, const BackboneOptions& options,
                         std::string name)
    : name_(std::move(name)),
      model_(config, weights, options.precision, resolvePosInterp(config, options), options.threads) {}

std::vector<FeatureGrid> ViTBackbone::extract(const std::vector<cv::Mat>& images, cv::Size input) {
  const int p = patchSize();
  if (input.width <= 0 || input.height <= 0 || input.width % p || input.height % p)
    throw Error(name_ + ": input size " + std::to_string(input.width) + "x" + std::to_string(input.height) +
                " is not a multiple of the patch size " + std::to_string(p));
  std::vector<ImageTensor> tensors;
  tensors.reserve(images.size());
  for (const cv::Mat& image : images)
    tensors.push_back(preprocessImage(image, input, model_.inputMean(), model_.inputStd()));
  std::vector<const float*> planes;
  for (const ImageTensor& t : tensors) planes.push_back(t.chw.data());
  return model_.forward(planes, input.height, input.width);
}

std::unique_ptr<ViTBackbone> openViTBackbone(const std::string& path, const BackboneOptions& options) {
  const ViTCheckpoint checkpoint = loadViTCheckpoint(path);
  return std::make_unique<ViTBackbone>(checkpoint.config, checkpoint.weights, options, checkpoint.paths.name);
}

}  // namespace artvs
