#pragma once
// Position information for a patch grid of Hp x Wp (BACKBONES.md): the resized DINOv2 learned position embedding,
// the C-RADIOv3 CPE crop and the DINOv3 rotary (RoPE) tables.
#include <vector>

namespace artvs {

// How the learned G x G grid is resized to Hp x Wp.
enum class PositionResize {
  BicubicHf,         // Keys a = -0.75, source = (dst + 0.5) * G / Hp - 0.5, taps clamped
  BicubicOfficial,   // as above with scale factor (Hp + 0.1) / G (torch.hub DINOv2)
  BicubicAntialias,  // PyTorch's antialiased separable cubic, a = -0.5 (dinov2_with_registers)
  // C-RADIOv3's CPE: bilinear (no antialias) to S x S with S = max(Hp, Wp), then the top-left Hp x Wp.
  CpeBilinear,             // align_corners False: source = max((dst + 0.5) * G / S - 0.5, 0) (RADIO at HEAD)
  CpeBilinearAlignCorners  // align_corners True: source = dst * (G - 1) / (S - 1) (RADIO before 2025-06-28)
};

// grid: [G, G, D] row-major; returns [Hp, Wp, D]. Returns the grid unchanged when Hp = Wp = G.
std::vector<float> resizePositionGrid(const float* grid, int G, int D, int Hp, int Wp, PositionResize mode);

// RoPE angles for the patch tokens of an Hp x Wp grid: cos and sin, [Hp * Wp, head_dim] each, in the layout of
// BACKBONES.md (angles [2 pi c_y f_k, 2 pi c_x f_k] repeated twice over the head dimension).
struct RopeTable {
  int tokens = 0, head_dim = 0;
  std::vector<float> cos, sin;
};
RopeTable makeRopeTable(int Hp, int Wp, int head_dim, double theta);

// Rotates one head vector in place: x' = x cos + rotate_half(x) sin, rotate_half(x) = [-x2, x1].
void applyRope(float* x, const float* cos, const float* sin, int head_dim);

}  // namespace artvs
