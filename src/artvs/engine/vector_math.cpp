#include "artvs/engine/vector_math.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "artvs/engine/bf16.h"

namespace artvs {

namespace {

template <typename Out, typename Store>
void layerNormImpl(const float* x, size_t x_stride, size_t rows, int d, const float* w, const float* b, float eps,
                   Out* out, size_t out_stride, Store store) {
#pragma omp parallel for schedule(static) if (rows * static_cast <size_t>(d) >= kMinParallelElements)
  for (size_t r = 0; r < rows; ++r) {
    const float* xr = x + r * x_stride;
    float sum = 0;
#pragma omp simd reduction(+ : sum)
    for (int i = 0; i < d; ++i) sum += xr[i];
    const float mean = sum / static_cast<float>(d);
    float sq = 0;
#pragma omp simd reduction(+ : sq)
    for (int i = 0; i < d; ++i) sq += (xr[i] - mean) * (xr[i] - mean);
    const float inv = 1.0f / std::sqrt(sq / static_cast<float>(d) + eps);
    store(xr, mean, inv, w, b, d, out + r * out_stride);
  }
}

#if defined(__AVX512F__)
// exp(x) for x <= 0 (softmax arguments): 2^n * p(r), r = x - n ln2 in [-ln2/2, ln2/2], Taylor polynomial of
// degree 6 (~1 ulp), or 4 (relative error < 5e-5, far below the 2^-9 of the bf16 probabilities it feeds).
template <int kDegree>
inline __m512 exp512(__m512 x) {
  static_assert(kDegree == 4 || kDegree == 6);
  x = _mm512_max_ps(x, _mm512_set1_ps(-87.0f));
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
  __m512 p;
  if constexpr (kDegree == 6) {
    p = _mm512_set1_ps(1.0f / 720);
    p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 120));
    p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 24));
  } else {
    p = _mm512_set1_ps(1.0f / 24);
  }
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 6));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(0.5f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(p, n);
}
#endif

// Writes p = exp(s - m) through `store(i, value)` and returns the sum; vectorised in blocks of 16. With a non-null
// `seen_max`, also raises *seen_max to the largest score on the way (the lazy-maximum softmax below).
// Only the AVX-512 path stores whole vectors through `store_vec`.
template <int kDegree, typename StoreVec, typename StoreOne>
float expAndSum(const float* s, int n, float m, [[maybe_unused]] StoreVec store_vec, StoreOne store_one,
                float* seen_max = nullptr) {
  int i = 0;
  float total = 0;
  float top = -std::numeric_limits<float>::infinity();
#if defined(__AVX512F__)
  const __m512 vm = _mm512_set1_ps(m);
  __m512 acc = _mm512_setzero_ps(), vtop = _mm512_set1_ps(top);
  for (; i + 16 <= n; i += 16) {
    const __m512 x = _mm512_loadu_ps(s + i);
    if (seen_max) vtop = _mm512_max_ps(vtop, x);
    const __m512 e = exp512<kDegree>(_mm512_sub_ps(x, vm));
    acc = _mm512_add_ps(acc, e);
    store_vec(i, e);
  }
  if (i < n) {
    const __mmask16 mask = static_cast<__mmask16>((1u << (n - i)) - 1);
    const __m512 x = _mm512_maskz_loadu_ps(mask, s + i);
    if (seen_max) vtop = _mm512_mask_max_ps(vtop, mask, vtop, x);
    const __m512 e = exp512<kDegree>(_mm512_sub_ps(x, vm));
    alignas(64) float tmp[16];
    _mm512_store_ps(tmp, e);
    for (int j = 0; i + j < n; ++j) {
      total += tmp[j];
      store_one(i + j, tmp[j]);
    }
    i = n;
  }
  total += _mm512_reduce_add_ps(acc);
  if (seen_max) top = _mm512_reduce_max_ps(vtop);
#endif
  for (; i < n; ++i) {
    top = std::max(top, s[i]);
    const float e = std::exp(s[i] - m);
    total += e;
    store_one(i, e);
  }
  if (seen_max) *seen_max = std::max(*seen_max, top);
  return total;
}

float rowMax(const float* s, int n) {
  float m = -std::numeric_limits<float>::infinity();
  int i = 0;
#if defined(__AVX512F__)
  // Written out: GCC leaves a max reduction scalar (NaN ordering), which made it the hottest loop of attention.
  __m512 a = _mm512_set1_ps(m), b = a;
  for (; i + 32 <= n; i += 32) {
    a = _mm512_max_ps(a, _mm512_loadu_ps(s + i));
    b = _mm512_max_ps(b, _mm512_loadu_ps(s + i + 16));
  }
  for (; i + 16 <= n; i += 16) a = _mm512_max_ps(a, _mm512_loadu_ps(s + i));
  m = _mm512_reduce_max_ps(_mm512_max_ps(a, b));
#endif
  for (; i < n; ++i) m = std::max(m, s[i]);
  return m;
}

float updateMax(const float* s, int n, float* m, float* alpha) {
  const float m_new = std::max(*m, rowMax(s, n));
  *alpha = std::isinf(*m) ? 0.0f : std::exp(*m - m_new);
  *m = m_new;
  return m_new;
}

}  // namespace

void layerNormRows(const float* x, size_t x_stride, size_t rows, int d, const float* w, const float* b, float eps,
                   float* out, size_t out_stride) {
  layerNormImpl(x, x_stride, rows, d, w, b, eps, out, out_stride,
                [](const float* xr, float mean, float inv, const float* wv, const float* bv, int n, float* o) {
#pragma omp simd
                  for (int i = 0; i < n; ++i) o[i] = (xr[i] - mean) * inv * wv[i] + bv[i];
                });
}

void layerNormRowsBf16(const float* x, size_t x_stride, size_t rows, int d, const float* w, const float* b, float eps,
                       uint16_t* out, size_t out_stride) {
  layerNormImpl(x, x_stride, rows, d, w, b, eps, out, out_stride,
                [](const float* xr, float mean, float inv, const float* wv, const float* bv, int n, uint16_t* o) {
                  alignas(64) float tmp[1024];
                  for (int start = 0; start < n; start += 1024) {
                    const int len = std::min(1024, n - start);
#pragma omp simd
                    for (int i = 0; i < len; ++i) tmp[i] = (xr[start + i] - mean) * inv * wv[start + i] + bv[start + i];
                    floatsToBf16(tmp, o + start, static_cast<size_t>(len));
                  }
                });
}

float softmaxRowUpdate(const float* s, int n, float* m, float* p, float* alpha) {
  const float m_new = updateMax(s, n, m, alpha);
  return expAndSum<6>(
      s, n, m_new,
      [p](int i, auto v) {
#if defined(__AVX512F__)
        _mm512_storeu_ps(p + i, v);
#endif
      },
      [p](int i, float v) { p[i] = v; });
}

float softmaxRowUpdateBf16(const float* s, int n, float* m, uint16_t* p, float* alpha) {
  const auto store_vec = [p](int i, auto v) {
#if defined(__AVX512F__) && defined(__AVX512BF16__)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p + i), std::bit_cast<__m256i>(_mm512_cvtneps_pbh(v)));
#elif defined(__AVX512F__)
    alignas(64) float tmp[16];
    _mm512_store_ps(tmp, v);
    for (int j = 0; j < 16; ++j) p[i + j] = floatToBf16(tmp[j]);
#endif
  };
  const auto store_one = [p](int i, float v) { p[i] = floatToBf16(v); };
  // Lazy maximum (p never aliases s here): after a row's first tile, exponentials are taken against the running
  // maximum as it stands, and the tile is redone only if a score exceeds it by more than kLazyMargin. That drops
  // the separate max pass, the one that pulls each score row in from cache. Values up to e^16 stay far from
  // overflow, and the final division by the row sum cancels the choice of reference.
  constexpr float kLazyMargin = 16.0f;
  if (!std::isinf(*m)) {
    float seen = *m;
    const float sum = expAndSum<4>(s, n, *m, store_vec, store_one, &seen);
    if (seen <= *m + kLazyMargin) {
      *alpha = 1.0f;
      return sum;
    }
  }
  const float m_new = updateMax(s, n, m, alpha);
  return expAndSum<4>(s, n, m_new, store_vec, store_one);
}

}  // namespace artvs
