#pragma once
// The run-time choices of the ViT engine that no checkpoint states: arithmetic precision and the position-table
// resize rule (BACKBONES.md).
#include <string>

namespace artvs {

enum class Precision { F32, BF16 };

// How a learned position table is resized to another patch grid (BACKBONES.md). Hf: the default of every model
// (DINOv2 "hf" bicubic, C-RADIOv3 bilinear with align_corners false, as in transformers and RADIO at HEAD);
// Official: torch.hub DINOv2's offset 0.1; AlignCorners: C-RADIOv3 before RADIO commit cb07f55 (2025-06-28).
enum class PosInterp { Hf, Official, AlignCorners };

// "hf", "official", "align-corners" (also "align_corners"); an Error for anything else.
PosInterp parsePosInterp(const std::string& text);

}  // namespace artvs
