#pragma once
// The pre-norm ViT with LayerScale (BACKBONES.md "Common structure") for DINOv2, DINOv2 with registers, DINOv3 and
// C-RADIOv3: weights packed for oneDNN once at construction, a forward pass over a batch of equally sized images.
#include <array>
#include <cstddef>  // before feature_grid.h, which uses size_t without including it
#include <map>
#include <mutex>
#include <tuple>
#include <utility>
#include <vector>

#include "artvs/core/feature_grid.h"
#include "artvs/engine/blocked_attention.h"
#include "artvs/engine/compute_buffer.h"
#include "artvs/engine/dnnl_linear.h"
#include "artvs/engine/position_encoding.h"
#include "artvs/engine/vit_config.h"
#include "artvs/engine/vit_options.h"
#include "artvs/engine/vit_weights.h"

namespace artvs {

// Everything one forward pass writes: the activations, the attention tiles and the oneDNN scratchpads, sized at the
// first pass of an input shape and reused by the next ones (a servo loop passes one shape every frame). One
// workspace per thread that runs a model at the same time; a model has one of its own for forward() without one.
class ViTWorkspace {
 public:
  size_t bytes() const;  // what it holds now

 private:
  friend class ViTModel;
  ComputeBuffer patches, hidden, normed, qkv, q, k, v, context, mlp;
  std::vector<ComputeBuffer> linear_scratch;  // one per team thread
  BlockedAttention attention;
  std::tuple<int, int, int> prepared_for{0, 0, 0};  // (batch, tokens, threads) whose primitives exist
};

// The weights are read-only after construction: several threads may run one model at once, each with its own
// ViTWorkspace (the shared tables and primitives a new shape needs are created under a lock).
class ViTModel {
 public:
  // threads: OpenMP threads for oneDNN and our loops (0: all cores); set again at every call. On a machine shared
  // with other busy processes, OMP_WAIT_POLICY=passive in the environment avoids libgomp's spin-waiting, which then
  // costs a scheduler time slice at every parallel region. pos_interp: DINOv2's position-embedding resize.
  ViTModel(const ViTConfig& config, const ViTWeights& weights, Precision precision, PosInterp pos_interp, int threads);

  const ViTConfig& config() const { return config_; }
  Precision precision() const { return precision_; }
  // Per-channel normalisation of RGB in [0, 1] the model expects (preprocess.h).
  const std::array<float, 3>& inputMean() const { return input_mean_; }
  const std::array<float, 3>& inputStd() const { return input_std_; }

  // images: normalised RGB planes [3, height, width], all the same size (multiples of the patch size).
  // Returns the patch tokens of each image after the final norm (where the model has one), [height / p, width / p, D].
  // Uses the model's own workspace: one thread at a time.
  std::vector<FeatureGrid> forward(const std::vector<const float*>& images, int height, int width) {
    return forward(images, height, width, workspace_);
  }
  std::vector<FeatureGrid> forward(const std::vector<const float*>& images, int height, int width,
                                   ViTWorkspace& workspace);
  // Bytes of the model's own workspace (after the passes run so far) and of the packed weights.
  size_t workspaceBytes() const { return workspace_.bytes(); }

  // Debugging: the tokens entering layer 0 for one image, [prefix + patches, D], prefix first.
  std::vector<float> embed(const float* image, int height, int width);

 private:
  struct Layer {
    std::vector<float> norm1_w, norm1_b, norm2_w, norm2_b;
    PackedLinear qkv;   // q, k, v fused into one [3D, D] product
    PackedLinear proj;  // output projection, LayerScale 1 folded in, adds into the residual stream
    PackedLinear fc1;   // GELU fused
    PackedLinear fc2;   // LayerScale 2 folded in, adds into the residual stream
  };

  void setThreads() const;
  // Patch embedding + prefix tokens + position embedding for `images` into tokens [B, T, D] (f32).
  void embedTokens(const std::vector<const float*>& images, int height, int width, float* tokens, ViTWorkspace& ws);
  const std::vector<float>& patchPositions(int hp, int wp);
  const RopeTable& rope(int hp, int wp);
  // Rows [row_begin, row_end) of qkv [B * T, 3D] -> q, k, v [B * H, T, hd], all of the compute type (RoPE on
  // patch tokens when `rope` is given, q scaled).
  void splitHeads(const void* qkv, int tokens, int64_t row_begin, int64_t row_end, const RopeTable* rope, void* q,
                  void* k, void* v) const;
  void layerNorm(const float* x, size_t rows, const std::vector<float>& w, const std::vector<float>& b,
                 void* out) const;

  ViTConfig config_;
  Precision precision_;
  PosInterp pos_interp_;
  int threads_;
  DnnlType compute_;

  std::vector<float> cls_token_, register_tokens_, position_embeddings_;
  PackedLinear patch_embed_;
  std::vector<Layer> layers_;
  std::vector<float> norm_w_, norm_b_;
  std::array<float, 3> input_mean_{}, input_std_{};

  std::mutex tables_mutex_;                                            // guards the two caches below
  std::map<std::pair<int, int>, std::vector<float>> patch_positions_;  // resized embedding per grid
  std::map<std::pair<int, int>, RopeTable> ropes_;                     // RoPE tables per grid
  ViTWorkspace workspace_;
};

}  // namespace artvs
