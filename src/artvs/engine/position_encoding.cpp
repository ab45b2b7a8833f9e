#include "artvs/engine/position_encoding.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace artvs {

namespace {

// Sparse 1-D resampling matrix: output index i takes sum_j weight[i][j] * input[first[i] + j].
struct Resample1d {
  std::vector<int> first;
  std::vector<std::vector<double>> weight;
};

double keysCubic(double x, double a) {
  x = std::abs(x);
  if (x < 1) return ((a + 2) * x - (a + 3)) * x * x + 1;
  if (x < 2) return ((a * x - 5 * a) * x + 8 * a) * x - 4 * a;
  return 0;
}

// PyTorch upsample_bicubic2d, align_corners = False: 4 taps around floor(source), indices clamped to the border.
// The clamped taps are expanded into a dense row so that both kinds share one representation.
Resample1d bicubicClamped(int in, int out, double scale) {
  Resample1d r;
  for (int i = 0; i < out; ++i) {
    const double src = (i + 0.5) * scale - 0.5;  // no clamp to >= 0 in the cubic path
    const double fl = std::floor(src);
    const double t = src - fl;
    std::vector<double> row(static_cast<size_t>(in), 0.0);
    for (int k = -1; k <= 2; ++k) {
      const int idx = std::clamp(static_cast<int>(fl) + k, 0, in - 1);
      row[static_cast<size_t>(idx)] += keysCubic(t - k, -0.75);
    }
    r.first.push_back(0);
    r.weight.push_back(std::move(row));
  }
  return r;
}

// PyTorch's antialiased cubic (_upsample_bicubic2d_aa): support 2 * max(scale, 1), a = -0.5, weights normalised.
Resample1d bicubicAntialias(int in, int out) {
  Resample1d r;
  const double scale = static_cast<double>(in) / out;
  const double support = scale >= 1 ? 2.0 * scale : 2.0;
  const double invscale = scale >= 1 ? 1.0 / scale : 1.0;
  for (int i = 0; i < out; ++i) {
    const double center = scale * (i + 0.5);
    const int xmin = std::max(static_cast<int>(center - support + 0.5), 0);
    const int xmax = std::min(static_cast<int>(center + support + 0.5), in);
    std::vector<double> w;
    double total = 0;
    for (int j = xmin; j < xmax; ++j) {
      w.push_back(keysCubic((j - center + 0.5) * invscale, -0.5));
      total += w.back();
    }
    if (total != 0)
      for (double& x : w) x /= total;
    r.first.push_back(xmin);
    r.weight.push_back(std::move(w));
  }
  return r;
}

// PyTorch upsample_bilinear2d without antialias: two taps, the upper one clamped to the border.
Resample1d bilinear(int in, int out, bool align_corners) {
  Resample1d r;
  for (int i = 0; i < out; ++i) {
    const double src = align_corners ? (out > 1 ? static_cast<double>(i) * (in - 1) / (out - 1) : 0.0)
                                     : std::max((i + 0.5) * in / out - 0.5, 0.0);
    const int i0 = std::min(static_cast<int>(src), in - 1), i1 = std::min(i0 + 1, in - 1);
    const double t = src - i0;
    r.first.push_back(i0);
    r.weight.push_back(i1 == i0 ? std::vector<double>{1.0} : std::vector<double>{1.0 - t, t});
  }
  return r;
}

Resample1d makeResample(int in, int out, PositionResize mode) {
  switch (mode) {
    case PositionResize::CpeBilinear: return bilinear(in, out, false);
    case PositionResize::CpeBilinearAlignCorners: return bilinear(in, out, true);
    case PositionResize::BicubicHf: return bicubicClamped(in, out, static_cast<double>(in) / out);
    case PositionResize::BicubicOfficial: return bicubicClamped(in, out, in / (out + 0.1));
    case PositionResize::BicubicAntialias: return bicubicAntialias(in, out);
  }
  return {};
}

}  // namespace

std::vector<float> resizePositionGrid(const float* grid, int G, int D, int Hp, int Wp, PositionResize mode) {
  const size_t d = static_cast<size_t>(D);
  if (Hp == G && Wp == G) return std::vector<float>(grid, grid + static_cast<size_t>(G) * G * d);
  const bool cpe = mode == PositionResize::CpeBilinear || mode == PositionResize::CpeBilinearAlignCorners;
  // The CPE resizes both axes to S and crops: the first Hp (Wp) outputs of a G -> S resampling.
  const int S = std::max(Hp, Wp);
  Resample1d rows = makeResample(G, cpe ? S : Hp, mode), cols = makeResample(G, cpe ? S : Wp, mode);
  for (Resample1d* r : {&rows, &cols}) {
    const size_t keep = r == &rows ? static_cast<size_t>(Hp) : static_cast<size_t>(Wp);
    r->first.resize(keep);
    r->weight.resize(keep);
  }
  // Separable: first along x (G x G -> G x Wp), then along y (-> Hp x Wp), in double.
  std::vector<double> tmp(static_cast<size_t>(G) * Wp * d, 0.0);
  for (int y = 0; y < G; ++y)
    for (int x = 0; x < Wp; ++x) {
      double* o = &tmp[(static_cast<size_t>(y) * Wp + x) * d];
      const auto& w = cols.weight[static_cast<size_t>(x)];
      for (size_t j = 0; j < w.size(); ++j) {
        if (w[j] == 0) continue;
        const float* s = grid + (static_cast<size_t>(y) * G + static_cast<size_t>(cols.first[x]) + j) * d;
        for (size_t c = 0; c < d; ++c) o[c] += w[j] * s[c];
      }
    }
  std::vector<float> out(static_cast<size_t>(Hp) * Wp * d);
  std::vector<double> acc(d);
  for (int y = 0; y < Hp; ++y)
    for (int x = 0; x < Wp; ++x) {
      std::fill(acc.begin(), acc.end(), 0.0);
      const auto& w = rows.weight[static_cast<size_t>(y)];
      for (size_t j = 0; j < w.size(); ++j) {
        if (w[j] == 0) continue;
        const double* s = &tmp[((static_cast<size_t>(rows.first[y]) + j) * Wp + x) * d];
        for (size_t c = 0; c < d; ++c) acc[c] += w[j] * s[c];
      }
      float* o = &out[(static_cast<size_t>(y) * Wp + x) * d];
      for (size_t c = 0; c < d; ++c) o[c] = static_cast<float>(acc[c]);
    }
  return out;
}

RopeTable makeRopeTable(int Hp, int Wp, int head_dim, double theta) {
  RopeTable t;
  t.tokens = Hp * Wp;
  t.head_dim = head_dim;
  t.cos.resize(static_cast<size_t>(t.tokens) * head_dim);
  t.sin.resize(t.cos.size());
  const int quarter = head_dim / 4;
  for (int r = 0; r < Hp; ++r)
    for (int c = 0; c < Wp; ++c) {
      // Patch centres normalised to [-1, 1] per axis, each by its own grid size.
      const double cy = 2.0 * (r + 0.5) / Hp - 1.0, cx = 2.0 * (c + 0.5) / Wp - 1.0;
      const size_t base = (static_cast<size_t>(r) * Wp + c) * head_dim;
      for (int k = 0; k < quarter; ++k) {
        const double f = std::pow(theta, -4.0 * k / head_dim);
        const double ay = 2 * std::numbers::pi * cy * f, ax = 2 * std::numbers::pi * cx * f;
        for (int rep = 0; rep < 2; ++rep) {
          const size_t o = base + static_cast<size_t>(rep) * (head_dim / 2);
          t.cos[o + k] = static_cast<float>(std::cos(ay));
          t.sin[o + k] = static_cast<float>(std::sin(ay));
          t.cos[o + quarter + k] = static_cast<float>(std::cos(ax));
          t.sin[o + quarter + k] = static_cast<float>(std::sin(ax));
        }
      }
    }
  return t;
}

void applyRope(float* x, const float* cos, const float* sin, int head_dim) {
  // x * cos + rotate_half(x) * sin, with rotate_half(x) = (-x2, x1) for the halves x1, x2.
  const int half = head_dim / 2;
  for (int d = 0; d < half; ++d) {
    const float x1 = x[d], x2 = x[d + half];
    x[d] = x1 * cos[d] - x2 * sin[d];
    x[d + half] = x2 * cos[d + half] + x1 * sin[d + half];
  }
}

}  // namespace artvs
