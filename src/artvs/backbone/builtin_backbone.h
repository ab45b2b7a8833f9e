#pragma once
// The built-in, training-free dense backbone: needs no weights, same patch-grid semantics as the ViT engine
// (patch 16, native 256, one token per 16 x 16 patch of the network input).
#include <memory>
#include <vector>

#include "artvs/backbone/backbone.h"

namespace artvs {

enum class BuiltinDescriptor {
  OrientedGradients,  // dense DAISY-like: rectified directional derivatives, Gaussian-pooled on a 4 x 4 cell grid
  Sift,               // cv::SIFT::compute at every patch centre, upright (angle 0)
};

struct BuiltinBackboneParams {
  BuiltinDescriptor kind = BuiltinDescriptor::OrientedGradients;
  // Descriptor window sides in patches, one 128-D block per entry (concatenated, each block unit-norm). {4, 8}
  // matched best of the variants tried on translated photos (Klimt, Solvay; half-patch shifts included).
  std::vector<double> scales = {4.0, 8.0};
  bool root = true;  // RootSIFT (L1 normalise, square root) after the SIFT-style clip at 0.2
  // Subtract each cell's mean orientation response after the normalisation, then L2 again: noise and erased areas
  // (isotropic histograms) no longer match each other with cosines near 1. Backbone name "builtin-centred".
  bool centre_cells = false;
  double colour_weight = 0.0;  // > 0 appends the patch's mean CIE Lab colour (scaled to about unit range) times this
  // OrientedGradients only: the direct implementation (full-image Gaussian blur of every channel, then sampling),
  // about 10x slower; kept as the reference the fast sparse evaluation is tested and benchmarked against.
  bool reference = false;
};

std::unique_ptr<Backbone> makeBuiltinBackbone(const BackboneOptions& options = {});
std::unique_ptr<Backbone> makeBuiltinBackbone(const BuiltinBackboneParams& params, const BackboneOptions& options = {});

}  // namespace artvs
