#include "artvs/backbone/backbone.h"

#include <cstdlib>
#include <filesystem>

#include "artvs/backbone/builtin_backbone.h"
#include "artvs/backbone/vit_backbone.h"
#include "artvs/core/error.h"

namespace artvs {

std::unique_ptr<Backbone> openBackbone(const std::string& spec, const BackboneOptions& options) {
  if (spec == "builtin") return makeBuiltinBackbone(options);
  if (spec == "builtin-centred") {
    BuiltinBackboneParams params;
    params.centre_cells = true;
    return makeBuiltinBackbone(params, options);
  }
  std::error_code ec;
  if (std::filesystem::exists(spec, ec)) return openViTBackbone(spec, options);
  // A bare model name ("dinov3-vits16", "dinov2-small") is looked up under $ARTVS_WEIGHTS_DIR, or under weights/
  // (where scripts/fetch-weights.sh puts it) when the variable is unset.
  const char* weights_dir = std::getenv("ARTVS_WEIGHTS_DIR");
  const bool bare_name = !spec.empty() && spec.find('/') == std::string::npos;
  if (bare_name) {
    const bool from_env = weights_dir && *weights_dir;
    const std::filesystem::path candidate = std::filesystem::path(from_env ? weights_dir : "weights") / spec;
    if (std::filesystem::exists(candidate, ec)) return openViTBackbone(candidate.string(), options);
    throw Error("backbone '" + spec + "' not found: neither a path nor " + candidate.string() +
                (from_env ? " (ARTVS_WEIGHTS_DIR)" : " (set ARTVS_WEIGHTS_DIR or run scripts/fetch-weights.sh)"));
  }
  throw Error("backbone '" + spec + "' not found: not \"builtin\", \"builtin-centred\" or an existing checkpoint path");
}

}  // namespace artvs
