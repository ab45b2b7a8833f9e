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
  setThreads();
  const int D = config.hidden_size, F = config.mlp_hidden, p = config.patch_size;
  cls_token_ = w.cls_token;
  register_tokens_ = w.register_tokens;
  position_embeddings_ = w.position_embeddings;
  norm_w_ = w.norm_w;
  norm_b_ = w.norm_b;
  // The patch embedding stays in f32 in both modes: a small share of the work, and it feeds the whole network.
  patch_embed_ = PackedLinear(w.patch_w.data(), w.patch_b.data(), 3 * p * p, D, DnnlType::f32, DnnlType::f32, Epilogue::None);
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
    layer.qkv = PackedLinear(qkv_w.data(), qkv_b.data(), D, 3 * D, compute_, DnnlType::f32, Epilogue::None);
    const auto [ow, ob] = foldScale(l.o_w, l.o_b, l.ls1, D);
    layer.proj = PackedLinear(ow.data(), ob.data(), D, D, compute_, DnnlType::f32, Epilogue::AddToDst);
    layer.fc1 = PackedLinear(l.fc1_w.data(), l.fc1_b.data(), D, F, compute_, hidden_type, Epilogue::Gelu);
    const auto [f2w, f2b] = foldScale(l.fc2_w, l.fc2_b, l.ls2, F);
    layer.fc2 = PackedLinear(f2w.data(), f2b.data(), F, D, compute_, DnnlType::f32, Epilogue::AddToDst);
    layers_.push_back(std::move(layer));
  }
}

void ViTModel::setThreads() const { omp_set_num_threads(threads_ > 0 ? threads_ : omp_get_num_procs()); }

const std::vector<float>& ViTModel::patchPositions(int hp, int wp) {
  const auto key = std::make_pair(hp, wp);
  auto it = patch_positions_.find(key);
  if (it != patch_positions_.end()) return it->second;
  PositionResize mode = pos_interp_ == PosInterp::Official ? PositionResize::BicubicOfficial : PositionResize::BicubicHf;
  if (config_.variant == ViTVariant::Dinov2WithRegisters) mode = PositionResize::BicubicAntialias;
  const int G = config_.positionGrid(), D = config_.hidden_size;
  // Row 0 of the table is the CLS position; the G x G patch grid follows.
  auto grid = resizePositionGrid(position_embeddings_.data() + D, G, D, hp, wp, mode);
  return patch_positions_.emplace(key, std::move(grid)).first->second;
}

const RopeTable& ViTModel::rope(int hp, int wp) {
  const auto key = std::make_pair(hp, wp);
  auto it = ropes_.find(key);
  if (it == ropes_.end()) it = ropes_.emplace(key, makeRopeTable(hp, wp, config_.headDim(), config_.rope_theta)).first;
  return it->second;
}

void ViTModel::embedTokens(const std::vector<const float*>& images, int height, int width, float* tokens) {
  const int p = config_.patch_size, D = config_.hidden_size, hp = height / p, wp = width / p;
  const int prefix = config_.prefixTokens(), T = prefix + hp * wp, K = 3 * p * p;
  const size_t n_patches = static_cast<size_t>(hp) * wp, plane = static_cast<size_t>(height) * width;
  // Conv2d with kernel = stride = p as a product: one row per patch holding its pixels in (channel, ky, kx) order.
  float* patches = patches_.as<float>(n_patches * K);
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
    patch_embed_.run(patches, out + static_cast<size_t>(prefix) * D, static_cast<int>(n_patches));
    // Prefix: CLS (+ its position embedding), then registers, which get no position embedding (BACKBONES.md).
    for (int d = 0; d < D; ++d) out[d] = cls_token_[d] + (positions ? position_embeddings_[d] : 0.0f);
    std::copy(register_tokens_.begin(), register_tokens_.end(), out + D);
    if (positions) {
      float* patch_tokens = out + static_cast<size_t>(prefix) * D;
      for (size_t i = 0; i < n_patches * D; ++i) patch_tokens[i] += (*positions)[i];
    }
  }
}

void ViTModel::splitHeads(const float* qkv, int batch, int tokens, int hp, int wp, void* q, void* k, void* v) {
  const int D = config_.hidden_size, H = config_.num_heads, hd = config_.headDim(), prefix = config_.prefixTokens();
  const bool use_rope = config_.variant == ViTVariant::Dinov3;
  const RopeTable* table = use_rope ? &rope(hp, wp) : nullptr;
  const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
  const bool bf16 = compute_ == DnnlType::bf16;
  const int64_t rows = static_cast<int64_t>(batch) * tokens;
#pragma omp parallel for schedule(static)
  for (int64_t row = 0; row < rows; ++row) {
    const int64_t b = row / tokens, t = row % tokens;
    const float* src = qkv + row * 3 * D;
    float head[3][512];
    for (int h = 0; h < H; ++h) {
      for (int part = 0; part < 3; ++part) std::copy(src + part * D + h * hd, src + part * D + (h + 1) * hd, head[part]);
      if (table && t >= prefix) {  // RoPE on patch tokens only, on q and k
        const size_t at = static_cast<size_t>(t - prefix) * hd;
        applyRope(head[0], table->cos.data() + at, table->sin.data() + at, hd);
        applyRope(head[1], table->cos.data() + at, table->sin.data() + at, hd);
      }
      for (int d = 0; d < hd; ++d) head[0][d] *= scale;
      const size_t dst = static_cast<size_t>(((b * H + h) * tokens + t) * hd);
      // k is stored transposed ([head_dim, tokens] per head) so that q k^T is a plain product.
      const size_t kt = static_cast<size_t>((b * H + h) * tokens) * hd + static_cast<size_t>(t);
      if (bf16) {
        floatsToBf16(head[0], static_cast<uint16_t*>(q) + dst, static_cast<size_t>(hd));
        floatsToBf16(head[2], static_cast<uint16_t*>(v) + dst, static_cast<size_t>(hd));
        for (int d = 0; d < hd; ++d) static_cast<uint16_t*>(k)[kt + static_cast<size_t>(d) * tokens] = floatToBf16(head[1][d]);
      } else {
        std::copy(head[0], head[0] + hd, static_cast<float*>(q) + dst);
        std::copy(head[2], head[2] + hd, static_cast<float*>(v) + dst);
        for (int d = 0; d < hd; ++d) static_cast<float*>(k)[kt + static_cast<size_t>(d) * tokens] = head[1][d];
      }
    }
  }
}

void ViTModel::layerNorm(const float* x, size_t rows, const std::vector<float>& w, const std::vector<float>& b, void* out) const {
  const int D = config_.hidden_size;
  const auto eps = static_cast<float>(config_.layer_norm_eps);
  if (compute_ == DnnlType::bf16) layerNormRowsBf16(x, D, rows, D, w.data(), b.data(), eps, static_cast<uint16_t*>(out), D);
  else layerNormRows(x, D, rows, D, w.data(), b.data(), eps, static_cast<float*>(out), D);
}

std::vector<float> ViTModel::embed(const float* image, int height, int width) {
  setThreads();
  const int p = config_.patch_size;
  if (height <= 0 || width <= 0 || height % p || width % p)
    throw Error("ViT: input " + std::to_string(width) + "x" + std::to_string(height) + " is not a multiple of the patch size");
  const size_t T = static_cast<size_t>(config_.prefixTokens()) + static_cast<size_t>(height / p) * (width / p);
  std::vector<float> tokens(T * config_.hidden_size);
  embedTokens({image}, height, width, tokens.data());
  return tokens;
}

std::vector<FeatureGrid> ViTModel::forward(const std::vector<const float*>& images, int height, int width) {
  if (images.empty()) return {};
  setThreads();
  const int p = config_.patch_size, D = config_.hidden_size, F = config_.mlp_hidden, H = config_.num_heads;
  if (height <= 0 || width <= 0 || height % p || width % p)
    throw Error("ViT: input " + std::to_string(width) + "x" + std::to_string(height) + " is not a multiple of the patch size " +
                std::to_string(p));
  const int hp = height / p, wp = width / p, prefix = config_.prefixTokens(), T = prefix + hp * wp;
  const int B = static_cast<int>(images.size());
  const size_t M = static_cast<size_t>(B) * T, esize = compute_ == DnnlType::bf16 ? 2 : 4;
  if (M > static_cast<size_t>(INT32_MAX / std::max(3 * D, F))) throw Error("ViT: batch too large");

  float* h = hidden_.as<float>(M * D);  // the residual stream, always f32
  void* normed = normed_.reserve(M * D * esize);
  float* qkv = qkv_.as<float>(M * 3 * D);
  void* q = q_.reserve(M * D * esize);
  void* k = k_.reserve(M * D * esize);
  void* v = v_.reserve(M * D * esize);
  void* context = context_.reserve(M * D * esize);
  const size_t mlp_chunks = (M + kMlpRows - 1) / kMlpRows, mlp_rows = (M + mlp_chunks - 1) / mlp_chunks;
  void* mlp = mlp_.reserve(mlp_rows * F * esize);

  embedTokens(images, height, width, h);
  for (Layer& layer : layers_) {
    // h = h + ls1 * Attn(LN1(h))
    layerNorm(h, M, layer.norm1_w, layer.norm1_b, normed);
    layer.qkv.run(normed, qkv, static_cast<int>(M));
    splitHeads(qkv, B, T, hp, wp, q, k, v);
    attention_.run(q, k, v, B, H, T, config_.headDim(), compute_, context);
    layer.proj.run(context, h, static_cast<int>(M));
    // h = h + ls2 * MLP(LN2(h)), in equal chunks of rows
    for (size_t r0 = 0; r0 < M; r0 += mlp_rows) {
      const int rows = static_cast<int>(std::min<size_t>(mlp_rows, M - r0));
      float* hr = h + r0 * D;
      layerNorm(hr, static_cast<size_t>(rows), layer.norm2_w, layer.norm2_b, normed);
      layer.fc1.run(normed, mlp, rows);
      layer.fc2.run(mlp, hr, rows);
    }
  }
  // Final norm on the patch tokens only; prefix tokens are discarded.
  std::vector<FeatureGrid> grids;
  grids.reserve(images.size());
  const auto eps = static_cast<float>(config_.layer_norm_eps);
  for (int b = 0; b < B; ++b) {
    FeatureGrid g(hp, wp, D);
    layerNormRows(h + (static_cast<size_t>(b) * T + prefix) * D, D, static_cast<size_t>(hp) * wp, D, norm_w_.data(),
                  norm_b_.data(), eps, g.data.data(), D);
    grids.push_back(std::move(g));
  }
  return grids;
}

}  // namespace artvs
