#include "artvs/engine/builtin_backbone.h"

#include "artvs/core/error.h"

namespace artvs {

std::unique_ptr<Backbone> makeBuiltinBackbone(const BackboneOptions&) { throw Error("builtin backbone: not yet implemented"); }

}  // namespace artvs
