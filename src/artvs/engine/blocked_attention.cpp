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
  int64_t bq_max, bk_max, group;  // tile sizes and (image, head) pairs per batched product
};

namespace {

// T split into ceil(T / block) equal parts: no sliver tile at the end.
int64_t balancedBlock(int64_t T, int64_t block) {
  const int64_t parts = (T + block - 1) / block;
  return (T + parts - 1) / parts;
}

// A tile of g (image, head) pairs: {g, rows, cols} with these strides, or a plain matrix when g = 1. (oneDNN 2.6
// runs a 3-D product of batch 1 through its generic GEMM but the 2-D one through brgemm: P V gets 17% faster in
// bf16, 11% in f32, and Q K^T 5% in bf16.)
StridedMatrix tile(int64_t g, int64_t rows, int64_t cols, int64_t batch_stride, int64_t row_stride, int64_t col_stride,
                   DnnlType t) {
  if (g == 1) return {{rows, cols}, {row_stride, col_stride}, t};
  return {{g, rows, cols}, {batch_stride, row_stride, col_stride}, t};
}
StridedMatrix queryTile(int64_t g, int64_t bq, int64_t T, int64_t hd, DnnlType t) { return tile(g, bq, hd, T * hd, hd, 1, t); }
// K^T as a view of K stored like Q ([tokens, head_dim]): element (d, j) at j * hd + d.
StridedMatrix keyTile(int64_t g, int64_t bk, int64_t T, int64_t hd, DnnlType t) { return tile(g, hd, bk, T * hd, 1, hd, t); }
StridedMatrix valueTile(int64_t g, int64_t bk, int64_t T, int64_t hd, DnnlType t) { return tile(g, bk, hd, T * hd, hd, 1, t); }
StridedMatrix scoreTile(int64_t g, int64_t bq, int64_t bk, DnnlType t) { return tile(g, bq, bk, bq * bk, bk, 1, t); }
StridedMatrix outTile(int64_t g, int64_t bq, int64_t hd) { return tile(g, bq, hd, bq * hd, hd, 1, DnnlType::f32); }

}  // namespace

// Creates every product the tiling will need (primitive creation is serial; execution may then run in parallel).
void BlockedAttention::prepare(const Problem& pr) {
  std::vector<int64_t> groups{pr.group}, rows{pr.bq_max}, cols{pr.bk_max};
  if (pr.pairs % pr.group) groups.push_back(pr.pairs % pr.group);
  if (pr.T % pr.bq_max) rows.push_back(pr.T % pr.bq_max);
  if (pr.T % pr.bk_max) cols.push_back(pr.T % pr.bk_max);
  for (const int64_t g : groups)
    for (const int64_t bq : rows)
      for (const int64_t bk : cols) {
        matmuls_.prepare(queryTile(g, bq, pr.T, pr.hd, pr.type), keyTile(g, bk, pr.T, pr.hd, pr.type),
                         scoreTile(g, bq, bk, DnnlType::f32), false);
        for (const bool acc : {false, true})
          matmuls_.prepare(scoreTile(g, bq, bk, pr.type), valueTile(g, bk, pr.T, pr.hd, pr.type), outTile(g, bq, pr.hd), acc);
      }
}

void BlockedAttention::attendGroup(const Problem& pr, int64_t p0, int64_t g, int64_t q_begin, int64_t q_end,
                                   Workspace& ws) {
  const bool bf16 = pr.type == DnnlType::bf16;
  const int64_t T = pr.T, hd = pr.hd;
  float* scores = ws.scores.as<float>(static_cast<size_t>(g * pr.bq_max * pr.bk_max));
  void* probs = bf16 ? ws.probs.reserve(static_cast<size_t>(g * pr.bq_max * pr.bk_max) * 2) : scores;
  float* acc = ws.acc.as<float>(static_cast<size_t>(g * pr.bq_max * hd));
  float* row_max = ws.row_max.as<float>(static_cast<size_t>(g * pr.bq_max));
  float* row_sum = ws.row_sum.as<float>(static_cast<size_t>(g * pr.bq_max));
  // Inside the per-item parallel loop the row loops below run serially: no nested team per tile.
  const bool split_rows = !omp_in_parallel();
  for (int64_t q0 = q_begin; q0 < q_end; q0 += pr.bq_max) {
    const int64_t bq = std::min(pr.bq_max, T - q0);
    std::fill(row_max, row_max + g * bq, -std::numeric_limits<float>::infinity());
    std::fill(row_sum, row_sum + g * bq, 0.0f);
    const void* q_ptr = pr.q + static_cast<size_t>((p0 * T + q0) * hd) * pr.esize;
    for (int64_t k0 = 0; k0 < T; k0 += pr.bk_max) {
      const int64_t bk = std::min(pr.bk_max, T - k0);
      const bool first = k0 == 0;
      // S = Q K^T on this tile.
      const auto& qk = matmuls_.prepare(queryTile(g, bq, T, hd, pr.type), keyTile(g, bk, T, hd, pr.type),
                                        scoreTile(g, bq, bk, DnnlType::f32), false);
      const auto& pv = matmuls_.prepare(scoreTile(g, bq, bk, pr.type), valueTile(g, bk, T, hd, pr.type), outTile(g, bq, hd), !first);
      void* scratch = ws.scratchpad.reserve(std::max(qk.scratch_bytes, pv.scratch_bytes));
      BatchMatmulCache::execute(qk, q_ptr, pr.k + static_cast<size_t>((p0 * T + k0) * hd) * pr.esize, scores, scratch);

      // Running softmax: rescale what was accumulated so far by exp(m_old - m_new), add this tile's sums.
#pragma omp parallel for schedule(static) if (split_rows)
      for (int64_t r = 0; r < g * bq; ++r) {
        float alpha = 0;
        const float* s = scores + r * bk;
        const float sum = bf16 ? softmaxRowUpdateBf16(s, static_cast<int>(bk), &row_max[r],
                                                      static_cast<uint16_t*>(probs) + r * bk, &alpha)
                               : softmaxRowUpdate(s, static_cast<int>(bk), &row_max[r], static_cast<float*>(probs) + r * bk,
                                                  &alpha);
        row_sum[r] = row_sum[r] * alpha + sum;
        if (!first && alpha != 1.0f) {
          float* o = acc + r * hd;
#pragma omp simd
          for (int64_t d = 0; d < hd; ++d) o[d] *= alpha;
        }
      }
      // O (+)= P V.
      BatchMatmulCache::execute(pv, probs, pr.v + static_cast<size_t>((p0 * T + k0) * hd) * pr.esize, acc, scratch);
    }
    // Normalise and merge heads: out[b, q0 + i, h * hd + d].
#pragma omp parallel for schedule(static) if (split_rows)
    for (int64_t r = 0; r < g * bq; ++r) {
      const int64_t pair = p0 + r / bq, token = q0 + r % bq;
      const int64_t b = pair / pr.heads, h = pair % pr.heads;
      const float inv = 1.0f / row_sum[r];
      const float* o = acc + r * hd;
      const size_t dst = static_cast<size_t>(((b * T + token) * pr.heads + h) * hd);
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
}

BlockedAttention::Problem BlockedAttention::problem(const void* q, const void* k, const void* v, int batch, int heads,
                                                   int tokens, int head_dim, DnnlType type, void* out) {
  return {static_cast<const uint8_t*>(q), static_cast<const uint8_t*>(k), static_cast<const uint8_t*>(v), out, heads, tokens,
          head_dim, static_cast<int64_t>(batch) * heads, type, type == DnnlType::bf16 ? 2u : 4u,
          balancedBlock(tokens, kQueryBlock), balancedBlock(tokens, kKeyBlock), 1};
}

void BlockedAttention::attendItem(const Problem& pr, int64_t item, Workspace& ws) {
  const int64_t query_blocks = (pr.T + pr.bq_max - 1) / pr.bq_max;
  const int64_t q0 = (item % query_blocks) * pr.bq_max;
  attendGroup(pr, item / query_blocks, 1, q0, std::min(pr.T, q0 + pr.bq_max), ws);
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
  Problem pr = problem(q, k, v, batch, heads, tokens, head_dim, type, out);
  const int threads = omp_get_max_threads();
  const int64_t items = pr.pairs * ((pr.T + pr.bq_max - 1) / pr.bq_max);
  if (threads > 1 && items >= threads) {
    // Enough (image, head, query tile) items to share out: each thread takes whole items, its products and
    // softmax serial, so a layer's attention is one parallel region. (Parallel products per tile instead cost
    // a thread hand-off per product: about 15% of a full-resolution pass went to waking threads.)
    prepare(pr);
    workspaces_.resize(std::max<size_t>(workspaces_.size(), static_cast<size_t>(threads)));
#pragma omp parallel for schedule(dynamic, 1)
    for (int64_t item = 0; item < items; ++item)
      attendItem(pr, item, workspaces_[static_cast<size_t>(omp_get_thread_num())]);
    return;
  }
  // Few items (one image, one core or tiny inputs): the tiles run one after the other, each product and softmax
  // parallel inside, several (image, head) pairs per product.
  pr.group = std::clamp<int64_t>(kScoresPerTile / (pr.bq_max * pr.bk_max), 1, pr.pairs);
  workspaces_.resize(std::max<size_t>(workspaces_.size(), 1));
  for (int64_t p0 = 0; p0 < pr.pairs; p0 += pr.group)
    attendGroup(pr, p0, std::min(pr.group, pr.pairs - p0), 0, pr.T, workspaces_[0]);
}

}  // namespace artvs
