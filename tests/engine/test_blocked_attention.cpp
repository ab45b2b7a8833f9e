// Blocked (online-softmax) attention against a plain double-precision softmax(q k^T) v, on inputs large enough
// for several query and key tiles (the running maximum and, in bf16, its lazy update are then exercised), on one
// thread and with the (image, head, query tile) items shared out over two (also when there are fewer items).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>
#include <vector>

#include "artvs/engine/bf16.h"
#include "artvs/engine/blocked_attention.h"

namespace artvs {
namespace {

struct AttentionCase {
  int batch, heads, tokens, head_dim, threads;
  bool bf16;
  bool spike = false;  // one key in the last tile scores far above the rest: the running maximum jumps late
};

class BlockedAttentionTest : public ::testing::TestWithParam<AttentionCase> {};

TEST_P(BlockedAttentionTest, EqualsPlainSoftmaxAttention) {
  const AttentionCase c = GetParam();
  if (c.bf16 && !dnnlHasBf16Matmul()) GTEST_SKIP() << "oneDNN has no bf16 matmul on this CPU (needs AVX-512)";
  const int pairs = c.batch * c.heads, T = c.tokens, hd = c.head_dim;
  const size_t n = static_cast<size_t>(pairs) * T * hd;
  std::mt19937 gen(11);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  // Scores of a few units so that the softmax is neither flat nor one-hot; bf16 rounding applied up front so that
  // the reference sees exactly the engine's inputs.
  std::vector<float> q(n), k(n), v(n);
  for (auto* t : {&q, &k, &v})
    for (float& x : *t) {
      x = normal(gen) * (t == &q ? 0.3f : 1.0f);
      if (c.bf16) x = bf16ToFloat(floatToBf16(x));
    }
  if (c.spike)
    for (int p = 0; p < pairs; ++p)
      for (int d = 0; d < hd; ++d) {
        // k_j = 12 * sum of the queries' signs: q . k_j is tens above the typical score for most queries.
        float sign_sum = 0;
        for (int t = 0; t < T; ++t) sign_sum += q[(static_cast<size_t>(p) * T + t) * hd + d] > 0 ? 1.0f : -1.0f;
        float& x = k[(static_cast<size_t>(p) * T + T - 5) * hd + d];
        x = sign_sum > 0 ? 12.0f : -12.0f;
      }
  std::vector<float> out_f32(n);
  std::vector<uint16_t> q16(n), k16(n), v16(n), out16(n);
  omp_set_num_threads(c.threads);
  BlockedAttention attention;
  if (c.bf16) {
    floatsToBf16(q.data(), q16.data(), n);
    floatsToBf16(k.data(), k16.data(), n);
    floatsToBf16(v.data(), v16.data(), n);
    attention.run(q16.data(), k16.data(), v16.data(), c.batch, c.heads, T, hd, DnnlType::bf16, out16.data());
    for (size_t i = 0; i < n; ++i) out_f32[i] = bf16ToFloat(out16[i]);
  } else {
    attention.run(q.data(), k.data(), v.data(), c.batch, c.heads, T, hd, DnnlType::f32, out_f32.data());
  }
  omp_set_num_threads(omp_get_num_procs());

  double max_err = 0;  // in units of the allowed difference
  std::vector<double> w(static_cast<size_t>(T));
  for (int p = 0; p < pairs; ++p) {
    const int b = p / c.heads, h = p % c.heads;
    for (int i = 0; i < T; ++i) {
      const float* qi = &q[(static_cast<size_t>(p) * T + i) * hd];
      double m = -INFINITY, sum = 0;
      for (int j = 0; j < T; ++j) {
        const float* kj = &k[(static_cast<size_t>(p) * T + j) * hd];
        double s = 0;
        for (int d = 0; d < hd; ++d) s += static_cast<double>(qi[d]) * kj[d];
        w[static_cast<size_t>(j)] = s;
        m = std::max(m, s);
      }
      for (double& s : w) sum += (s = std::exp(s - m));
      for (int d = 0; d < hd; ++d) {
        double o = 0;
        for (int j = 0; j < T; ++j) o += w[static_cast<size_t>(j)] * v[(static_cast<size_t>(p) * T + j) * hd + d];
        const float got = out_f32[((static_cast<size_t>(b) * T + i) * c.heads + h) * hd + d];
        // f32: accumulation order only. bf16: probabilities and output each rounded to 8 mantissa bits.
        const double ref = o / sum, allowed = c.bf16 ? 5e-3 + 8e-3 * std::abs(ref) : 2e-5;
        max_err = std::max(max_err, std::abs(ref - got) / allowed);
      }
    }
  }
  EXPECT_LE(max_err, 1.0) << "largest difference in units of the allowed error: " << max_err;
}

// More tokens than one key tile (and several query tiles), the last tile of each shorter; and fewer.
constexpr int kLong = BlockedAttention::kKeyBlock + 200;
constexpr int kShort = BlockedAttention::kQueryBlock * 2 + 60;
INSTANTIATE_TEST_SUITE_P(Paths, BlockedAttentionTest,
                         ::testing::Values(AttentionCase{1, 2, kLong, 64, 1, false},        // one thread
                                           AttentionCase{1, 2, kLong, 64, 2, false},        // tiles shared over threads
                                           AttentionCase{2, 2, kShort, 32, 2, false},       // a batch, other head size
                                           AttentionCase{1, 1, 300, 64, 2, false},          // one item, two threads
                                           AttentionCase{1, 2, kLong, 64, 2, true},         // bf16, shared tiles
                                           AttentionCase{1, 1, kLong, 64, 1, true},         // bf16, one thread
                                           AttentionCase{1, 2, kLong, 64, 2, false, true},  // late maximum
                                           AttentionCase{1, 2, kLong, 64, 2, true, true}));

}  // namespace
}  // namespace artvs
