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
#pragma omp parallel for schedule(static)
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
// exp(x) for x <= 0 (softmax arguments): 2^n * p(r), r = x - n ln2 in [-ln2/2, ln2/2], degree-6 polynomial (~1 ulp).
inline __m512 exp512(__m512 x) {
  x = _mm512_max_ps(x, _mm512_set1_ps(-87.0f));
  const __m512 n = _mm512_roundscale_ps(_mm512_mul_ps(x, _mm512_set1_ps(1.44269504088896341f)),
                                        _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
  __m512 r = _mm512_fnmadd_ps(n, _mm512_set1_ps(0.693359375f), x);
  r = _mm512_fnmadd_ps(n, _mm512_set1_ps(-2.12194440e-4f), r);
  __m512 p = _mm512_set1_ps(1.0f / 720);
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 120));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 24));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f / 6));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(0.5f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  p = _mm512_fmadd_ps(p, r, _mm512_set1_ps(1.0f));
  return _mm512_scalef_ps(p, n);
}
#endif

// Writes p = exp(s - m) through `store(i, value)` and returns the sum; vectorised in blocks of 16.
template <typename StoreVec, typename StoreOne>
float expAndSum(const float* s, int n, float m, StoreVec store_vec, StoreOne store_one) {
  int i = 0;
  float total = 0;
#if defined(__AVX512F__)
  const __m512 vm = _mm512_set1_ps(m);
  __m512 acc = _mm512_setzero_ps();
  for (; i + 16 <= n; i += 16) {
    const __m512 e = exp512(_mm512_sub_ps(_mm512_loadu_ps(s + i), vm));
    acc = _mm512_add_ps(acc, e);
    store_vec(i, e);
  }
  if (i < n) {
    const __mmask16 mask = static_cast<__mmask16>((1u << (n - i)) - 1);
    const __m512 e = exp512(_mm512_sub_ps(_mm512_maskz_loadu_ps(mask, s + i), vm));
    alignas(64) float tmp[16];
    _mm512_store_ps(tmp, e);
    for (int j = 0; i + j < n; ++j) {
      total += tmp[j];
      store_one(i + j, tmp[j]);
    }
    i = n;
  }
  total += _mm512_reduce_add_ps(acc);
#endif
  for (; i < n; ++i) {
    const float e = std::exp(s[i] - m);
    total += e;
    store_one(i, e);
  }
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
                    for (int i = 0; i < len; ++i)
                      tmp[i] = (xr[start + i] - mean) * inv * wv[start + i] + bv[start + i];
                    floatsToBf16(tmp, o + start, static_cast<size_t>(len));
                  }
                });
}

float softmaxRowUpdate(const float* s, int n, float* m, float* p, float* alpha) {
  const float m_new = updateMax(s, n, m, alpha);
  return expAndSum(
      s, n, m_new,
      [p](int i, auto v) {
#if defined(__AVX512F__)
        _mm512_storeu_ps(p + i, v);
#endif
      },
      [p](int i, float v) { p[i] = v; });
}

float softmaxRowUpdateBf16(const float* s, int n, float* m, uint16_t* p, float* alpha) {
  const float m_new = updateMax(s, n, m, alpha);
  return expAndSum(
      s, n, m_new,
      [p](int i, auto v) {
#if defined(__AVX512F__) && defined(__AVX512BF16__)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(p + i), std::bit_cast<__m256i>(_mm512_cvtneps_pbh(v)));
#elif defined(__AVX512F__)
        alignas(64) float tmp[16];
        _mm512_store_ps(tmp, v);
        for (int j = 0; j < 16; ++j) p[i + j] = floatToBf16(tmp[j]);
#endif
      },
      [p](int i, float v) { p[i] = floatToBf16(v); });
}

}  // namespace artvs
