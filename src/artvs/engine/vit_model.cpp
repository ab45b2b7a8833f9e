#include "artvs/engine/vit_model.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"
#include "artvs/engine/bf16.h"
#include "artvs/engine/vector_math.h"

namespace artvs {

namespace {

using Epilogue = PackedLinear::Epilogue;

// LayerScale folded into the preceding projection: ls * (W x + b) = (ls W) x + ls b, row i of W scaled by ls[i].
std::pair<std::vector<float>, std::vector<float>> foldScale(const std::vector<float>& w, const std::vector<float>& b,
                                                            const std::vector<float>& ls, int in) {
  std::vector<float> ws(w), bs(b);
  for (size_t o = 0; o < ls.size(); ++o) {
    for (int i = 0; i < in; ++i) ws[o * static_cast<size_t>(in) + static_cast<size_t>(i)] *= ls[o];
    bs[o] *= ls[o];
  }
  return {std::move(ws), std::move(bs)};
}

// Rows of the MLP processed together: keeps the hidden activations of one chunk in cache.
constexpr int kMlpRows = 1024;

}  // namespace

ViTModel::ViTModel(const ViTConfig& config, const ViTWeights& w, Precision precision, PosInterp pos_interp, int threads)
    : config_(config),
      precision_(precision),
      pos_interp_(pos_interp),
      threads_(threads),
      compute_(precision == Precision::BF16 ? DnnlType::bf16 : DnnlType::f32) {
  if (threads < 0) throw Error("ViT: threads must be >= 0 (0: all cores)");
  if (precision == Precision::BF16 && !dnnlHasBf16Matmul())
    throw Error("ViT: bf16 precision needs a CPU where oneDNN has a bf16 matmul (AVX-512); use f32 on this one");
  setThreads();
  const int D = config.hidden_size, F = config.mlp_hidden, p = config.patch_size;
  cls_token_ = w.cls_token;
  register_tokens_ = w.register_tokens;
  position_embeddings_ = w.position_embeddings;
  norm_w_ = w.norm_w;
  norm_b_ = w.norm_b;
  if (w.input_mean.size() != 3 || w.input_std.size() != 3) throw Error("ViT: input mean and std need 3 channels");
  for (int c = 0; c < 3; ++c) {
    input_mean_[static_cast<size_t>(c)] = w.input_mean[static_cast<size_t>(c)];
    input_std_[static_cast<size_t>(c)] = w.input_std[static_cast<size_t>(c)];
    if (!(input_std_[static_cast<size_t>(c)] > 0)) throw Error("ViT: input std must be positive");
  }
  // The patch embedding stays in f32 in both modes: a small share of the work, and it feeds the whole network.
  patch_embed_ =
      PackedLinear(w.patch_w.data(), w.patch_b.data(), 3 * p * p, D, DnnlType::f32, DnnlType::f32, Epilogue::None);
  const DnnlType hidden_type = compute_;
  for (const ViTLayerWeights& l : w.layers) {
    Layer layer;
    layer.norm1_w = l.norm1_w;
    layer.norm1_b = l.norm1_b;
    layer.norm2_w = l.norm2_w;
    layer.norm2_b = l.norm2_b;
    std::vector<float> qkv_w, qkv_b;
    for (const auto* part : {&l.q_w, &l.k_w, &l.v_w}) qkv_w.insert(qkv_w.end(), part->begin(), part->end());
    for (const auto* part : {&l.q_b, &l.k_b, &l.v_b}) qkv_b.insert(qkv_b.end(), part->begin(), part->end());
    // In bf16 mode q, k, v leave the product as bf16: half the bytes through memory for the head split, which
    // is bandwidth-bound (RoPE then rounds once more; far inside the bf16 tolerance).
    layer.qkv = PackedLinear(qkv_w.data(), qkv_b.data(), D, 3 * D, compute_, compute_, Epilogue::None);
    const auto [ow, ob] = foldScale(l.o_w, l.o_b, l.ls1, D);
    layer.proj = PackedLinear(ow.data(), ob.data(), D, D, compute_, DnnlType::f32, Epilogue::AddToDst);
    layer.fc1 = PackedLinear(l.fc1_w.data(), l.fc1_b.data(), D, F, compute_, hidden_type, Epilogue::Gelu);
    const auto [f2w, f2b] = foldScale(l.fc2_w, l.fc2_b, l.ls2, F);
    layer.fc2 = PackedLinear(f2w.data(), f2b.data(), F, D, compute_, DnnlType::f32, Epilogue::AddToDst);
    layers_.push_back(std::move(layer));
  }
}

void ViTModel::setThreads() const { omp_set_num_threads(threads_ > 0 ? threads_ : omp_get_num_procs()); }

size_t ViTWorkspace::bytes() const {
  size_t total = attention.bytes();
  for (const ComputeBuffer* b : {&patches, &hidden, &normed, &qkv, &q, &k, &v, &context, &mlp}) total += b->capacity();
  for (const ComputeBuffer& b : linear_scratch) total += b.capacity();
  return total;
}

const std::vector<float>& ViTModel::patchPositions(int hp, int wp) {
  const std::lock_guard lock(tables_mutex_);  // map nodes never move: the reference outlives the lock
  const auto key = std::make_pair(hp, wp);
  auto it = patch_positions_.find(key);
  if (it != patch_positions_.end()) return it->second;
  PositionResize mode =
      pos_interp_ == PosInterp::Official ? PositionResize::BicubicOfficial : PositionResize::BicubicHf;
  if (config_.variant == ViTVariant::Dinov2WithRegisters) mode = PositionResize::BicubicAntialias;
  const bool cpe = config_.variant == ViTVariant::CRadioV3;
  if (cpe)
    mode =
        pos_interp_ == PosInterp::AlignCorners ? PositionResize::CpeBilinearAlignCorners : PositionResize::CpeBilinear;
  const int G = config_.positionGrid(), D = config_.hidden_size;
  // DINOv2: row 0 of the table is the CLS position, the G x G patch grid follows; the CPE table has no CLS row.
  auto grid = resizePositionGrid(position_embeddings_.data() + (cpe ? 0 : D), G, D, hp, wp, mode);
  return patch_positions_.emplace(key, std::move(grid)).first->second;
}

const RopeTable& ViTModel::rope(int hp, int wp) {
  const std::lock_guard lock(tables_mutex_);
  const auto key = std::make_pair(hp, wp);
  auto it = ropes_.find(key);
  if (it == ropes_.end()) it = ropes_.emplace(key, makeRopeTable(hp, wp, config_.headDim(), config_.rope_theta)).first;
  return it->second;
}

void ViTModel::embedTokens(const std::vector<const float*>& images, int height, int width, float* tokens,
                           ViTWorkspace& ws) {
  const int p = config_.patch_size, D = config_.hidden_size, hp = height / p, wp = width / p;
  const int prefix = config_.prefixTokens(), T = prefix + hp * wp, K = 3 * p * p;
  const size_t n_patches = static_cast<size_t>(hp) * wp, plane = static_cast<size_t>(height) * width;
  // Conv2d with kernel = stride = p as a product: one row per patch holding its pixels in (channel, ky, kx) order.
  float* patches = ws.patches.as<float>(n_patches * K);
  if (ws.linear_scratch.empty()) ws.linear_scratch.resize(1);
  const std::vector<float>* positions = config_.learnedPositions() ? &patchPositions(hp, wp) : nullptr;
  for (size_t b = 0; b < images.size(); ++b) {
    const float* img = images[b];
#pragma omp parallel for schedule(static)
    for (int r = 0; r < hp; ++r)
      for (int c = 0; c < wp; ++c) {
        float* row = patches + (static_cast<size_t>(r) * wp + c) * K;
        for (int ch = 0; ch < 3; ++ch)
          for (int ky = 0; ky < p; ++ky) {
            const float* src = img + ch * plane + static_cast<size_t>(r * p + ky) * width + static_cast<size_t>(c) * p;
            std::copy(src, src + p, row + (ch * p + ky) * p);
          }
      }
    float* out = tokens + b * static_cast<size_t>(T) * D;
    patch_embed_.run(patches, out + static_cast<size_t>(prefix) * D, static_cast<int>(n_patches),
                     ws.linear_scratch.front());
    // Prefix: CLS (+ DINOv2's CLS position embedding), then registers, which get no position embedding; C-RADIOv3's
    // CLS tokens get none either (BACKBONES.md).
    std::copy(cls_token_.begin(), cls_token_.end(), out);
    if (positions && config_.variant != ViTVariant::CRadioV3)
      for (int d = 0; d < D; ++d) out[d] += position_embeddings_[d];
    std::copy(register_tokens_.begin(), register_tokens_.end(), out + cls_token_.size());
    if (positions) {
      float* patch_tokens = out + static_cast<size_t>(prefix) * D;
      for (size_t i = 0; i < n_patches * D; ++i) patch_tokens[i] += (*positions)[i];
    }
  }
}

namespace {

// One head's slice of a q, k or v row, as f32 (for RoPE and scaling) and back to the compute type.
inline void loadHead(const float* src, int n, float* out) { std::copy(src, src + n, out); }
inline void loadHead(const uint16_t* src, int n, float* out) {
#pragma omp simd
  for (int i = 0; i < n; ++i) out[i] = bf16ToFloat(src[i]);
}
inline void storeHead(const float* src, int n, float* out) { std::copy(src, src + n, out); }
inline void storeHead(const float* src, int n, uint16_t* out) { floatsToBf16(src, out, static_cast<size_t>(n)); }

// qkv [B, T, 3D] -> q, k, v [B * H, T, hd], all of type Elem (f32 or bf16).
template <typename Elem>
void splitHeadsOf(const Elem* qkv, int64_t row_begin, int64_t row_end, int tokens, int D, int H, int hd, int prefix,
                  const RopeTable* table, float scale, Elem* q, Elem* k, Elem* v) {
  for (int64_t row = row_begin; row < row_end; ++row) {
    const int64_t b = row / tokens, t = row % tokens;
    const Elem* src = qkv + row * 3 * D;
    alignas(64) float qh[512], kh[512];
    for (int h = 0; h < H; ++h) {
      loadHead(src + h * hd, hd, qh);
      loadHead(src + D + h * hd, hd, kh);
      if (table && t >= prefix) {  // RoPE on patch tokens only, on q and k
        const size_t at = static_cast<size_t>(t - prefix) * hd;
        applyRope(qh, table->cos.data() + at, table->sin.data() + at, hd);
        applyRope(kh, table->cos.data() + at, table->sin.data() + at, hd);
      }
#pragma omp simd
      for (int d = 0; d < hd; ++d) qh[d] *= scale;
      const size_t dst = static_cast<size_t>(((b * H + h) * tokens + t) * hd);
      storeHead(qh, hd, q + dst);
      storeHead(kh, hd, k + dst);
      std::copy(src + 2 * D + h * hd, src + 2 * D + (h + 1) * hd, v + dst);
    }
  }
}

}  // namespace

void ViTModel::splitHeads(const void* qkv, int tokens, int64_t row_begin, int64_t row_end, const RopeTable* rope,
                          void* q, void* k, void* v) const {
  const float scale = 1.0f / std::sqrt(static_cast<float>(config_.headDim()));
  const int D = config_.hidden_size, H = config_.num_heads, hd = config_.headDim(), prefix = config_.prefixTokens();
  if (compute_ == DnnlType::bf16)
    splitHeadsOf(static_cast<const uint16_t*>(qkv), row_begin, row_end, tokens, D, H, hd, prefix, rope, scale,
                 static_cast<uint16_t*>(q), static_cast<uint16_t*>(k), static_cast<uint16_t*>(v));
  else
    splitHeadsOf(static_cast<const float*>(qkv), row_begin, row_end, tokens, D, H, hd, prefix, rope, scale,
                 static_cast<float*>(q), static_cast<float*>(k), static_cast<float*>(v));
}

void ViTModel::layerNorm(const float* x, size_t rows, const std::vector<float>& w, const std::vector<float>& b,
                         void* out) const {
  const int D = config_.hidden_size;
  const auto eps = static_cast<float>(config_.layer_norm_eps);
  if (compute_ == DnnlType::bf16)
    layerNormRowsBf16(x, D, rows, D, w.data(), b.data(), eps, static_cast<uint16_t*>(out), D);
  else layerNormRows(x, D, rows, D, w.data(), b.data(), eps, static_cast<float*>(out), D);
}

std::vector<float> ViTModel::embed(const float* image, int height, int width) {
  setThreads();
  const int p = config_.patch_size;
  if (height <= 0 || width <= 0 || height % p || width % p)
    throw Error("ViT: input " + std::to_string(width) + "x" + std::to_string(height) +
                " is not a multiple of the patch size");
  const size_t T = static_cast<size_t>(config_.prefixTokens()) + static_cast<size_t>(height / p) * (width / p);
  std::vector<float> tokens(T * config_.hidden_size);
  embedTokens({image}, height, width, tokens.data(), workspace_);
  return tokens;
}

std::vector<FeatureGrid> ViTModel::forward(const std::vector<const float*>& images, int height, int width,
                                           ViTWorkspace& ws) {
  if (images.empty()) return {};
  setThreads();
  const int p = config_.patch_size, D = config_.hidden_size, F = config_.mlp_hidden, H = config_.num_heads;
  if (height <= 0 || width <= 0 || height % p || width % p)
    throw Error("ViT: input " + std::to_string(width) + "x" + std::to_string(height) +
                " is not a multiple of the patch size " + std::to_string(p));
  const int hp = height / p, wp = width / p, prefix = config_.prefixTokens(), T = prefix + hp * wp;
  const int B = static_cast<int>(images.size());
  const size_t M = static_cast<size_t>(B) * T, esize = compute_ == DnnlType::bf16 ? 2 : 4;
  if (M > static_cast<size_t>(INT32_MAX / std::max(3 * D, F))) throw Error("ViT: batch too large");

  // Every thread owns a contiguous share of the token rows and runs the row-wise work of each layer (LayerNorm,
  // the products on its rows with oneDNN single-threaded inside the region, the head split, the MLP) on them;
  // only attention mixes rows, so a layer costs two barriers instead of a thread hand-off per operation (on this
  // 2-core VM a hand-off costs ~50 us, a fifth of a 256 x 256 pass), and each thread's rows stay in its cache.
  const int threads = std::max(1, std::min(omp_get_max_threads(), static_cast<int>(M)));
  std::vector<size_t> row_begin(static_cast<size_t>(threads) + 1);
  for (int t = 0; t <= threads; ++t)
    row_begin[static_cast<size_t>(t)] = M * static_cast<size_t>(t) / static_cast<size_t>(threads);
  // MLP rows per chunk: a thread's share in equal chunks of at most kMlpRows (the hidden activations stay in cache).
  const auto chunkRows = [](size_t rows) {
    const size_t chunks = std::max<size_t>(1, (rows + kMlpRows - 1) / kMlpRows);
    return (rows + chunks - 1) / chunks;
  };
  size_t mlp_rows = 0;
  for (int t = 0; t < threads; ++t)
    mlp_rows = std::max(mlp_rows, chunkRows(row_begin[static_cast<size_t>(t) + 1] - row_begin[static_cast<size_t>(t)]));
  // Primitives for every row count the shares use, created before the region (creating them inside would serialise
  // the team on the primitives' lock); a servo loop calls with the same shape every frame, so this runs once per
  // shape and workspace.
  if (ws.prepared_for != std::make_tuple(B, T, threads)) {
    for (Layer& layer : layers_)
      for (int t = 0; t < threads; ++t) {
        const size_t rows = row_begin[static_cast<size_t>(t) + 1] - row_begin[static_cast<size_t>(t)],
                     chunk = chunkRows(rows);
        for (PackedLinear* linear : {&layer.qkv, &layer.proj}) linear->prepare(static_cast<int>(rows));
        for (size_t r0 = 0; r0 < rows; r0 += chunk)
          for (PackedLinear* linear : {&layer.fc1, &layer.fc2})
            linear->prepare(static_cast<int>(std::min(chunk, rows - r0)));
      }
    ws.attention.prepareTeam(B, H, T, config_.headDim(), compute_, threads);
    if (ws.linear_scratch.size() < static_cast<size_t>(threads)) ws.linear_scratch.resize(static_cast<size_t>(threads));
    ws.prepared_for = std::make_tuple(B, T, threads);
  }
  const RopeTable* rope_table = config_.variant == ViTVariant::Dinov3 ? &rope(hp, wp) : nullptr;

  float* h = ws.hidden.as<float>(M * D);  // the residual stream, always f32
  uint8_t* normed = static_cast<uint8_t*>(ws.normed.reserve(M * D * esize));
  uint8_t* qkv = static_cast<uint8_t*>(ws.qkv.reserve(M * 3 * D * esize));
  void* q = ws.q.reserve(M * D * esize);
  void* k = ws.k.reserve(M * D * esize);
  void* v = ws.v.reserve(M * D * esize);
  uint8_t* context = static_cast<uint8_t*>(ws.context.reserve(M * D * esize));
  uint8_t* mlp = static_cast<uint8_t*>(ws.mlp.reserve(static_cast<size_t>(threads) * mlp_rows * F * esize));

  embedTokens(images, height, width, h, ws);
#pragma omp parallel num_threads(threads)
  {
    // Parts are dealt out by thread number; normally one per thread (a smaller team takes several each).
    const auto team = static_cast<size_t>(omp_get_num_threads()), me = static_cast<size_t>(omp_get_thread_num());
    const auto forMyParts = [&](auto&& work) {
      for (size_t part = me; part < static_cast<size_t>(threads); part += team)
        work(row_begin[part], row_begin[part + 1] - row_begin[part]);
    };
    uint8_t* my_mlp = mlp + me * mlp_rows * F * esize;
    ComputeBuffer& my_scratch = ws.linear_scratch[me];
    for (Layer& layer : layers_) {
      // h = h + ls1 * Attn(LN1(h))
      forMyParts([&](size_t r_begin, size_t rows) {
        layerNorm(h + r_begin * D, rows, layer.norm1_w, layer.norm1_b, normed + r_begin * D * esize);
        layer.qkv.run(normed + r_begin * D * esize, qkv + r_begin * 3 * D * esize, static_cast<int>(rows), my_scratch);
        splitHeads(qkv, T, static_cast<int64_t>(r_begin), static_cast<int64_t>(r_begin + rows), rope_table, q, k, v);
      });
#pragma omp barrier
      ws.attention.runInTeam(q, k, v, B, H, T, config_.headDim(), compute_, context);  // ends with a barrier
      forMyParts([&](size_t r_begin, size_t rows) {
        layer.proj.run(context + r_begin * D * esize, h + r_begin * D, static_cast<int>(rows), my_scratch);
        // h = h + ls2 * MLP(LN2(h)), in chunks of rows
        const size_t chunk = chunkRows(rows);
        for (size_t r0 = r_begin; r0 < r_begin + rows; r0 += chunk) {
          const int n = static_cast<int>(std::min(chunk, r_begin + rows - r0));
          layerNorm(h + r0 * D, static_cast<size_t>(n), layer.norm2_w, layer.norm2_b, normed + r0 * D * esize);
          layer.fc1.run(normed + r0 * D * esize, my_mlp, n, my_scratch);
          layer.fc2.run(my_mlp, h + r0 * D, n, my_scratch);
        }
      });
      // The next layer's LayerNorm reads only rows this thread wrote: no barrier needed here.
    }
  }
  // Final norm on the patch tokens only (C-RADIOv3 has none); prefix tokens are discarded.
  std::vector<FeatureGrid> grids;
  grids.reserve(images.size());
  const auto eps = static_cast<float>(config_.layer_norm_eps);
  const size_t n_patches = static_cast<size_t>(hp) * wp;
  for (int b = 0; b < B; ++b) {
    FeatureGrid g(hp, wp, D);
    const float* patch_tokens = h + (static_cast<size_t>(b) * T + prefix) * D;
    if (config_.final_norm)
      layerNormRows(patch_tokens, D, n_patches, D, norm_w_.data(), norm_b_.data(), eps, g.data.data(), D);
    else std::copy(patch_tokens, patch_tokens + n_patches * D, g.data.begin());
    grids.push_back(std::move(g));
  }
  return grids;
}

}  // namespace artvs
