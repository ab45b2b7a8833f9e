#include "artvs/engine/blocked_attention.h"

#include <algorithm>
#include <limits>

#include "artvs/engine/bf16.h"
#include "artvs/engine/vector_math.h"

namespace artvs {

void BlockedAttention::run(const void* q, const void* k, const void* v, int batch, int heads, int tokens, int head_dim,
                           DnnlType type, void* out) {
  const bool bf16 = type == DnnlType::bf16;
  const size_t esize = bf16 ? 2 : 4;
  const int64_t T = tokens, hd = head_dim, pairs = static_cast<int64_t>(batch) * heads;
  // Equal tiles (no sliver at the end): T split into ceil(T / block) parts.
  const auto balanced = [T](int64_t block) {
    const int64_t parts = (T + block - 1) / block;
    return (T + parts - 1) / parts;
  };
  const int64_t bq_max = balanced(kQueryBlock), bk_max = balanced(kKeyBlock);
  // Several (image, head) pairs per batched product when tiles are small, bounded by the score budget.
  const int64_t group_max = std::clamp<int64_t>(kScoresPerTile / (bq_max * bk_max), 1, pairs);

  float* scores = scores_.as<float>(static_cast<size_t>(group_max * bq_max * bk_max));
  void* probs = bf16 ? probs_.reserve(static_cast<size_t>(group_max * bq_max * bk_max) * 2) : scores;
  float* acc = acc_.as<float>(static_cast<size_t>(group_max * bq_max * hd));
  float* row_max = row_max_.as<float>(static_cast<size_t>(group_max * bq_max));
  float* row_sum = row_sum_.as<float>(static_cast<size_t>(group_max * bq_max));
  const auto* qb = static_cast<const uint8_t*>(q);
  const auto* kb = static_cast<const uint8_t*>(k);
  const auto* vb = static_cast<const uint8_t*>(v);

  for (int64_t p0 = 0; p0 < pairs; p0 += group_max) {
    const int64_t g = std::min(group_max, pairs - p0);
    for (int64_t q0 = 0; q0 < T; q0 += bq_max) {
      const int64_t bq = std::min(bq_max, T - q0);
      std::fill(row_max, row_max + g * bq, -std::numeric_limits<float>::infinity());
      std::fill(row_sum, row_sum + g * bq, 0.0f);
      const StridedMatrix qm{{g, bq, hd}, {T * hd, hd, 1}, type};
      const StridedMatrix om{{g, bq, hd}, {bq * hd, hd, 1}, DnnlType::f32};
      const void* q_ptr = qb + static_cast<size_t>((p0 * T + q0) * hd) * esize;
      for (int64_t k0 = 0; k0 < T; k0 += bk_max) {
        const int64_t bk = std::min(bk_max, T - k0);
        // S = Q K^T on this tile; K is stored transposed, [head_dim, tokens] per pair.
        const StridedMatrix kt{{g, hd, bk}, {T * hd, T, 1}, type};
        const StridedMatrix sm{{g, bq, bk}, {bq * bk, bk, 1}, DnnlType::f32};
        const size_t kv_offset = static_cast<size_t>((p0 * T + k0) * hd) * esize;
        const size_t kt_offset = static_cast<size_t>(p0 * T * hd + k0) * esize;
        matmuls_.run(qm, q_ptr, kt, kb + kt_offset, sm, scores, false);

        // Running softmax: rescale what was accumulated so far by exp(m_old - m_new), add this tile's sums.
        const bool first = k0 == 0;
#pragma omp parallel for schedule(static)
        for (int64_t r = 0; r < g * bq; ++r) {
          float alpha = 0;
          const float* s = scores + r * bk;
          const float sum = bf16 ? softmaxRowUpdateBf16(s, static_cast<int>(bk), &row_max[r],
                                                        static_cast<uint16_t*>(probs) + r * bk, &alpha)
                                 : softmaxRowUpdate(s, static_cast<int>(bk), &row_max[r], static_cast<float*>(probs) + r * bk,
                                                    &alpha);
          row_sum[r] = row_sum[r] * alpha + sum;
          if (!first) {
            float* o = acc + r * hd;
#pragma omp simd
            for (int64_t d = 0; d < hd; ++d) o[d] *= alpha;
          }
        }
        // O (+)= P V.
        const StridedMatrix pm{{g, bq, bk}, {bq * bk, bk, 1}, type};
        const StridedMatrix vm{{g, bk, hd}, {T * hd, hd, 1}, type};
        matmuls_.run(pm, probs, vm, vb + kv_offset, om, acc, !first);
      }
      // Normalise and merge heads: out[b, q0 + i, h * hd + d].
#pragma omp parallel for schedule(static)
      for (int64_t r = 0; r < g * bq; ++r) {
        const int64_t pair = p0 + r / bq, token = q0 + r % bq;
        const int64_t b = pair / heads, h = pair % heads;
        const float inv = 1.0f / row_sum[r];
        const float* o = acc + r * hd;
        const size_t dst = static_cast<size_t>(((b * T + token) * heads + h) * hd);
        if (bf16) {
          uint16_t* d16 = static_cast<uint16_t*>(out) + dst;
          for (int64_t d = 0; d < hd; ++d) d16[d] = floatToBf16(o[d] * inv);
        } else {
          float* d32 = static_cast<float*>(out) + dst;
#pragma omp simd
          for (int64_t d = 0; d < hd; ++d) d32[d] = o[d] * inv;
        }
      }
    }
  }
}

}  // namespace artvs
