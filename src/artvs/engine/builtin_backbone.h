#pragma once
// The built-in, training-free dense backbone: needs no weights, same patch-grid semantics as the ViT engine.
#include <memory>

#include "artvs/engine/backbone.h"

namespace artvs {

std::unique_ptr<Backbone> makeBuiltinBackbone(const BackboneOptions& options = {});

}  // namespace artvs
