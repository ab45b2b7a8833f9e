#pragma once
// Row kernels of the forward pass that are not matrix products: LayerNorm and the exponential of the softmax,
// written so that the compiler vectorises them (AVX-512 intrinsics where available).
#include <cstddef>
#include <cstdint>

namespace artvs {

// Below this many elements a row kernel runs on the calling thread: waking a sleeping OpenMP worker (passive wait
// policy, virtualised machine) costs about 50 us, more than a LayerNorm of a 256 x 256 image's 261 tokens takes.
inline constexpr size_t kMinParallelElements = size_t{1} << 19;

// out[r] = (x[r] - mean) / sqrt(var + eps) * w + b for `rows` rows of width d (biased variance, in f32).
// Rows of x are `x_stride` apart, rows of out `out_stride` apart. Runs in parallel over rows
// when rows * d >= kMinParallelElements.
void layerNormRows(const float* x, size_t x_stride, size_t rows, int d, const float* w, const float* b, float eps,
                   float* out, size_t out_stride);
void layerNormRowsBf16(const float* x, size_t x_stride, size_t rows, int d, const float* w, const float* b, float eps,
                       uint16_t* out, size_t out_stride);

// Online-softmax update of one score row s[0..n): m = max(m, max s); p = exp(s - m); returns sum p and sets *alpha to
// exp(m_old - m_new), the factor that rescales the earlier partial sums. p may alias s.
float softmaxRowUpdate(const float* s, int n, float* m, float* p, float* alpha);
// The same for bf16 probabilities, with a lazily updated m: the reference of the exponentials, at most 16 below the
// true running maximum (m rises only when a score exceeds it by more than that; only then is alpha < 1).
float softmaxRowUpdateBf16(const float* s, int n, float* m, uint16_t* p, float* alpha);

}  // namespace artvs
