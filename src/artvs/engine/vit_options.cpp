#include "artvs/engine/vit_options.h"

#include "artvs/core/error.h"

namespace artvs {

PosInterp parsePosInterp(const std::string& text) {
  if (text == "hf") return PosInterp::Hf;
  if (text == "official") return PosInterp::Official;
  if (text == "align-corners" || text == "align_corners") return PosInterp::AlignCorners;
  throw Error("pos_interp: expected hf, official or align-corners, got '" + text + "'");
}

}  // namespace artvs
