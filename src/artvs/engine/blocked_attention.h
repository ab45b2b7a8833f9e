#pragma once
// Multi-head attention softmax(q k^T) v over tiles of queries and keys with a running (online) softmax, so that the
// heads x N x N score tensor is never held for large N (flash-attention style; products through oneDNN).
#include <cstdint>
#include <vector>

#include "artvs/engine/compute_buffer.h"
#include "artvs/engine/dnnl_linear.h"

namespace artvs {

class BlockedAttention {
 public:
  // q, k, v: [batch * heads, tokens, head_dim] of `type` (f32 or bf16); q already scaled by head_dim^-0.5.
  // out: [batch, tokens, heads * head_dim] of `type` (heads merged back, ready for the output projection).
  // Opens its own parallel region over the (image, head, query tile) items.
  void run(const void* q, const void* k, const void* v, int batch, int heads, int tokens, int head_dim, DnnlType type,
           void* out);

  // The same from inside a parallel region: prepareTeam() once before the region (on one thread), then every
  // thread of the team calls runInTeam() with the same arguments; the (image, head, query tile) items are shared
  // out and all threads leave when the last item is done.
  void prepareTeam(int batch, int heads, int tokens, int head_dim, DnnlType type, int threads);
  void runInTeam(const void* q, const void* k, const void* v, int batch, int heads, int tokens, int head_dim,
                 DnnlType type, void* out);

  // Bytes of the scratch tiles the workers hold now.
  size_t bytes() const;

  // Tile sizes (tokens), balanced so that no sliver tile remains; small inputs run as a single tile per head.
  static constexpr int kQueryBlock = 320;
  static constexpr int kKeyBlock = 1536;

 private:
  // Scratch of one worker: score tile, probabilities (bf16 mode), output accumulator, running max and sum, oneDNN.
  struct Workspace {
    ComputeBuffer scores, probs, acc, row_max, row_sum, scratchpad;
  };
  struct Problem;
  static Problem problem(const void* q, const void* k, const void* v, int batch, int heads, int tokens, int head_dim,
                         DnnlType type, void* out);
  void prepare(const Problem& pr);
  // One item of the shared schedule: an (image, head) pair's query tile against all key tiles.
  void attendItem(const Problem& pr, int64_t item, Workspace& ws);

  BatchMatmulCache matmuls_;
  std::vector<Workspace> workspaces_;
};

}  // namespace artvs
