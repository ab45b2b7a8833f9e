#include "artvs/engine/bf16.h"

#include <immintrin.h>

namespace artvs {

void floatsToBf16(const float* in, uint16_t* out, size_t n) {
  size_t i = 0;
#if defined(__AVX512BF16__) && defined(__AVX512F__)
  for (; i + 16 <= n; i += 16) {
    const __m256bh v = _mm512_cvtneps_pbh(_mm512_loadu_ps(in + i));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), std::bit_cast<__m256i>(v));
  }
#endif
  for (; i < n; ++i) out[i] = floatToBf16(in[i]);
}

}  // namespace artvs
