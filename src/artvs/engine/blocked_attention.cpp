#include "artvs/engine/blocked_attention.h"

#include <omp.h>

#include <algorithm>
#include <limits>

#include "artvs/engine/bf16.h"
#include "artvs/engine/vector_math.h"

namespace artvs {

struct BlockedAttention::Problem {
  const uint8_t *q, *k, *v;
  void* out;
  int64_t heads, T, hd, pairs;
  DnnlType type;
  size_t esize;
  int64_t bq_max, bk_max;  // tile sizes (tokens)
};

namespace {

// T split into ceil(T / block) equal parts: no sliver tile at the end.
int64_t balancedBlock(int64_t T, int64_t block) {
  const int64_t parts = (T + block - 1) / block;
  return (T + parts - 1) / parts;
}

// One (image, head) pair's tiles as plain 2-D strided matrices (oneDNN 2.6 sends a 2-D product to brgemm but a
// 3-D one of batch 1 to its generic GEMM: P V 17 % faster in bf16, 11 % in f32, Q K^T 5 % in bf16).
StridedMatrix queryTile(int64_t bq, int64_t hd, DnnlType t) { return {{bq, hd}, {hd, 1}, t}; }
// K^T as a view of K stored like Q ([tokens, head_dim]): element (d, j) at j * hd + d.
StridedMatrix keyTile(int64_t bk, int64_t hd, DnnlType t) { return {{hd, bk}, {1, hd}, t}; }
StridedMatrix valueTile(int64_t bk, int64_t hd, DnnlType t) { return {{bk, hd}, {hd, 1}, t}; }
StridedMatrix scoreTile(int64_t bq, int64_t bk, DnnlType t) { return {{bq, bk}, {bk, 1}, t}; }
StridedMatrix outTile(int64_t bq, int64_t hd) { return {{bq, hd}, {hd, 1}, DnnlType::f32}; }

}  // namespace

size_t BlockedAttention::bytes() const {
  size_t total = 0;
  for (const Workspace& w : workspaces_)
    for (const ComputeBuffer* b : {&w.scores, &w.probs, &w.acc, &w.row_max, &w.row_sum, &w.scratchpad})
      total += b->capacity();
  return total;
}

// Creates every product the tiling will need (primitive creation is serial; execution may then run in parallel).
void BlockedAttention::prepare(const Problem& pr) {
  std::vector<int64_t> rows{pr.bq_max}, cols{pr.bk_max};
  if (pr.T % pr.bq_max) rows.push_back(pr.T % pr.bq_max);
  if (pr.T % pr.bk_max) cols.push_back(pr.T % pr.bk_max);
  for (const int64_t bq : rows)
    for (const int64_t bk : cols) {
      matmuls_.prepare(queryTile(bq, pr.hd, pr.type), keyTile(bk, pr.hd, pr.type), scoreTile(bq, bk, DnnlType::f32),
                       false);
      for (const bool acc : {false, true})
        matmuls_.prepare(scoreTile(bq, bk, pr.type), valueTile(bk, pr.hd, pr.type), outTile(bq, pr.hd), acc);
    }
}

// One work item: query rows [q0, q0 + bq) of (image, head) pair `pair`, all key tiles, on the calling thread.
void BlockedAttention::attendItem(const Problem& pr, int64_t item, Workspace& ws) {
  const bool bf16 = pr.type == DnnlType::bf16;
  const int64_t T = pr.T, hd = pr.hd, query_blocks = (T + pr.bq_max - 1) / pr.bq_max;
  const int64_t pair = item / query_blocks, q0 = (item % query_blocks) * pr.bq_max, bq = std::min(pr.bq_max, T - q0);
  float* scores = ws.scores.as<float>(static_cast<size_t>(pr.bq_max * pr.bk_max));
  void* probs = bf16 ? ws.probs.reserve(static_cast<size_t>(pr.bq_max * pr.bk_max) * 2) : scores;
  float* acc = ws.acc.as<float>(static_cast<size_t>(pr.bq_max * hd));
  float* row_max = ws.row_max.as<float>(static_cast<size_t>(pr.bq_max));
  float* row_sum = ws.row_sum.as<float>(static_cast<size_t>(pr.bq_max));
  std::fill(row_max, row_max + bq, -std::numeric_limits<float>::infinity());
  std::fill(row_sum, row_sum + bq, 0.0f);
  const void* q_ptr = pr.q + static_cast<size_t>((pair * T + q0) * hd) * pr.esize;
  for (int64_t k0 = 0; k0 < T; k0 += pr.bk_max) {
    const int64_t bk = std::min(pr.bk_max, T - k0);
    const bool first = k0 == 0;
    // S = Q K^T on this tile.
    const auto& qk =
        matmuls_.prepare(queryTile(bq, hd, pr.type), keyTile(bk, hd, pr.type), scoreTile(bq, bk, DnnlType::f32), false);
    const auto& pv = matmuls_.prepare(scoreTile(bq, bk, pr.type), valueTile(bk, hd, pr.type), outTile(bq, hd), !first);
    void* scratch = ws.scratchpad.reserve(std::max(qk.scratch_bytes, pv.scratch_bytes));
    const size_t kv_at = static_cast<size_t>((pair * T + k0) * hd) * pr.esize;
    BatchMatmulCache::execute(qk, q_ptr, pr.k + kv_at, scores, scratch);
    // Running softmax: rescale what was accumulated so far by exp(m_old - m_new), add this tile's sums.
    for (int64_t r = 0; r < bq; ++r) {
      float alpha = 0;
      const float* s = scores + r * bk;
      const float sum =
          bf16 ? softmaxRowUpdateBf16(s, static_cast<int>(bk), &row_max[r], static_cast<uint16_t*>(probs) + r * bk,
                                      &alpha)
               : softmaxRowUpdate(s, static_cast<int>(bk), &row_max[r], static_cast<float*>(probs) + r * bk, &alpha);
      row_sum[r] = row_sum[r] * alpha + sum;
      if (!first && alpha != 1.0f) {
        float* o = acc + r * hd;
#pragma omp simd
        for (int64_t d = 0; d < hd; ++d) o[d] *= alpha;
      }
    }
    // O (+)= P V.
    BatchMatmulCache::execute(pv, probs, pr.v + kv_at, acc, scratch);
  }
  // Normalise and merge heads: out[b, q0 + i, h * hd + d].
  const int64_t b = pair / pr.heads, h = pair % pr.heads;
  for (int64_t r = 0; r < bq; ++r) {
    const float inv = 1.0f / row_sum[r];
    const float* o = acc + r * hd;
    const size_t dst = static_cast<size_t>(((b * T + q0 + r) * pr.heads + h) * hd);
    if (bf16) {
      alignas(64) float scaled[512];  // head_dim <= 512 (checked with the config)
#pragma omp simd
      for (int64_t d = 0; d < hd; ++d) scaled[d] = o[d] * inv;
      floatsToBf16(scaled, static_cast<uint16_t*>(pr.out) + dst, static_cast<size_t>(hd));
    } else {
      float* d32 = static_cast<float*>(pr.out) + dst;
#pragma omp simd
      for (int64_t d = 0; d < hd; ++d) d32[d] = o[d] * inv;
    }
  }
}

BlockedAttention::Problem BlockedAttention::problem(const void* q, const void* k, const void* v, int batch, int heads,
                                                    int tokens, int head_dim, DnnlType type, void* out) {
  return {static_cast<const uint8_t*>(q),
          static_cast<const uint8_t*>(k),
          static_cast<const uint8_t*>(v),
          out,
          heads,
          tokens,
          head_dim,
          static_cast<int64_t>(batch) * heads,
          type,
          type == DnnlType::bf16 ? 2u : 4u,
          balancedBlock(tokens, kQueryBlock),
          balancedBlock(tokens, kKeyBlock)};
}

void BlockedAttention::prepareTeam(int batch, int heads, int tokens, int head_dim, DnnlType type, int threads) {
  prepare(problem(nullptr, nullptr, nullptr, batch, heads, tokens, head_dim, type, nullptr));
  workspaces_.resize(std::max<size_t>(workspaces_.size(), static_cast<size_t>(threads)));
}

void BlockedAttention::runInTeam(const void* q, const void* k, const void* v, int batch, int heads, int tokens,
                                 int head_dim, DnnlType type, void* out) {
  const Problem pr = problem(q, k, v, batch, heads, tokens, head_dim, type, out);
  const int64_t items = pr.pairs * ((pr.T + pr.bq_max - 1) / pr.bq_max);
  Workspace& ws = workspaces_[static_cast<size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 1)
  for (int64_t item = 0; item < items; ++item) attendItem(pr, item, ws);
}

void BlockedAttention::run(const void* q, const void* k, const void* v, int batch, int heads, int tokens, int head_dim,
                           DnnlType type, void* out) {
  // Each thread takes whole items, its products and softmax serial: a layer's attention is one parallel region.
  // (Parallel products per tile cost a thread hand-off per product: ~15 % of a full-resolution pass.)
  const int threads = omp_get_max_threads();
  prepareTeam(batch, heads, tokens, head_dim, type, threads);
#pragma omp parallel num_threads(threads)
  runInTeam(q, k, v, batch, heads, tokens, head_dim, type, out);
}

}  // namespace artvs
