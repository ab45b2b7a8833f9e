// ViT engine throughput on random weights of the real sizes (ViT-S: 12 layers, D 384, 6 heads; C-RADIOv3-B: 12
// layers, D 768, 12 heads, 8 prefix tokens), against a plain oneDNN matrix-product peak measured in the same run.
// Counters: GFLOP/s (forward pass FLOPs counted analytically), fraction of the product peak of the same precision,
// images/s, peak resident memory.
//   bench_vit --benchmark_counters_tabular=true [--threads=N] [--benchmark_filter='matmul|cradio']
// On a machine shared with other busy processes run it with OMP_WAIT_POLICY=passive (see vit_model.h).
// The full-resolution case is 1440 x 1072 (90 x 67 patches of 16): 1080 is not a multiple of 16.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "artvs/core/memory.h"
#include "artvs/core/random.h"
#include "artvs/core/timer.h"
#include "artvs/engine/dnnl_linear.h"
#include "artvs/engine/vit_model.h"

namespace {

using artvs::Precision;
using artvs::ViTConfig;

std::map<Precision, double> g_peak_gflops;    // filled by the matmul benchmarks, which run first
std::map<std::string, double> g_f32_seconds;  // per case, for the bf16 speed-up
int g_threads = 0;                            // --threads=N (0: all cores)

const char* precisionName(Precision p) { return p == Precision::BF16 ? "bf16" : "f32"; }

// Forward-pass FLOPs of one image: patch embedding + per layer qkv, attention (q k^T and p v), projection, MLP.
double forwardFlops(const ViTConfig& c, int height, int width) {
  const double p = c.patch_size, D = c.hidden_size, F = c.mlp_hidden;
  const double patches = (height / c.patch_size) * (width / c.patch_size), T = patches + c.prefixTokens();
  const double per_layer = 2 * T * D * 3 * D + 4 * T * T * D + 2 * T * D * D + 4 * T * D * F;
  return 2 * patches * 3 * p * p * D + c.num_layers * per_layer;
}

void BM_MatmulPeak(benchmark::State& state, Precision precision) {
  using dnnl::memory;
  const int64_t n = state.range(0);
  const auto type = precision == Precision::BF16 ? memory::data_type::bf16 : memory::data_type::f32;
  const memory::desc a({n, n}, type, memory::format_tag::ab), b_any({n, n}, type, memory::format_tag::any),
      c({n, n}, memory::data_type::f32, memory::format_tag::ab);
  const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(a, b_any, c), artvs::dnnlEngine());
  memory am(a, artvs::dnnlEngine()), bm(pd.weights_desc(), artvs::dnnlEngine()), cm(c, artvs::dnnlEngine());
  std::fill_n(static_cast<uint8_t*>(am.get_data_handle()), a.get_size(), uint8_t{0x3c});
  std::fill_n(static_cast<uint8_t*>(bm.get_data_handle()), pd.weights_desc().get_size(), uint8_t{0x3c});
  dnnl::matmul mm(pd);
  const auto run = [&] {
    mm.execute(artvs::dnnlStream(), {{DNNL_ARG_SRC, am}, {DNNL_ARG_WEIGHTS, bm}, {DNNL_ARG_DST, cm}});
    artvs::dnnlStream().wait();
  };
  run();
  const artvs::Stopwatch clock;
  for (auto _ : state) run();
  const double seconds = clock.seconds() / static_cast<double>(state.iterations());
  const double gflops = 2.0 * static_cast<double>(n * n * n) * 1e-9 / seconds;
  g_peak_gflops[precision] = std::max(g_peak_gflops[precision], gflops);
  state.counters["GFLOP/s"] = gflops;
}

// Models are built once per (variant, precision) and reused across cases.
artvs::ViTModel& model(const ViTConfig& config, Precision precision) {
  static std::map<std::pair<int, Precision>, std::unique_ptr<artvs::ViTModel>> models;
  const auto key = std::make_pair(static_cast<int>(config.variant), precision);
  auto& slot = models[key];
  if (!slot)
    slot = std::make_unique<artvs::ViTModel>(config, artvs::randomViTWeights(config, 7), precision,
                                             artvs::PosInterp::Hf, g_threads);
  return *slot;
}

void BM_ViT(benchmark::State& state, std::string label, ViTConfig config, int width, int height, int batch,
            Precision precision) {
  artvs::ViTModel& m = model(config, precision);
  artvs::Rng rng(11);
  std::vector<std::vector<float>> images(static_cast<size_t>(batch), std::vector<float>(size_t(3) * width * height));
  for (auto& img : images)
    for (float& x : img) x = static_cast<float>(rng.normal());
  std::vector<const float*> planes;
  for (const auto& img : images) planes.push_back(img.data());
  const size_t resident_before = artvs::currentResidentBytes();  // models built, inputs made, no pass of this shape
  m.forward(planes, height, width);  // warm-up: primitives for these shapes, position tables, scratch buffers
  artvs::resetPeakResident();
  const artvs::Stopwatch clock;
  for (auto _ : state) benchmark::DoNotOptimize(m.forward(planes, height, width));
  const double seconds = clock.seconds() / static_cast<double>(state.iterations());

  const double gflops = forwardFlops(config, height, width) * batch * 1e-9 / seconds;
  state.counters["GFLOP/s"] = gflops;
  state.counters["img/s"] = batch / seconds;
  // Fraction of the oneDNN product peak of the same precision (measured first in this run).
  state.counters["of_peak"] = g_peak_gflops.count(precision) ? gflops / g_peak_gflops[precision] : 0.0;
  // peak_MB: the whole process (every model built so far); pass_MB: what this shape's passes added to it (scratch
  // buffers, primitives, position tables; buffers grown by an earlier, larger case of the same model do not count).
  state.counters["peak_MB"] = static_cast<double>(artvs::peakResidentBytes()) / (1 << 20);
  state.counters["pass_MB"] = static_cast<double>(artvs::peakResidentBytes() - resident_before) / (1 << 20);
  if (precision == Precision::F32) g_f32_seconds[label] = seconds;
  else if (g_f32_seconds.count(label)) state.counters["bf16_speedup"] = g_f32_seconds[label] / seconds;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--threads=", 0) == 0) g_threads = std::stoi(std::string(argv[i]).substr(10));
  omp_set_num_threads(g_threads > 0 ? g_threads : omp_get_num_procs());
  benchmark::RegisterBenchmark("matmul_peak/f32", BM_MatmulPeak, Precision::F32)
      ->Arg(2048)
      ->Unit(benchmark::kMillisecond);
  // Without a bf16 matmul (AVX2-only CPUs under oneDNN 2.7) the bf16 rows are left out, and said so.
  const bool bf16 = artvs::dnnlHasBf16Matmul();
  if (!bf16) std::printf("bench_vit: oneDNN has no bf16 matmul on this CPU (needs AVX-512): f32 rows only\n");
  if (bf16)
    benchmark::RegisterBenchmark("matmul_peak/bf16", BM_MatmulPeak, Precision::BF16)
        ->Arg(2048)
        ->Unit(benchmark::kMillisecond);
  const ViTConfig v2 = artvs::dinov2SmallConfig(), v3 = artvs::dinov3SmallConfig(), radio = artvs::cradioV3BaseConfig();
  struct Case {
    std::string name;
    ViTConfig config;
    int width, height, batch;
  };
  const std::vector<Case> cases = {{"dinov2_s14_224", v2, 224, 224, 1},
                                   {"dinov3_s16_256", v3, 256, 256, 1},
                                   {"dinov3_s16_256_x36", v3, 256, 256, 36},
                                   {"dinov3_s16_1440x1072", v3, 1440, 1072, 1},
                                   {"cradiov3_b16_256", radio, 256, 256, 1},
                                   {"cradiov3_b16_256_x36", radio, 256, 256, 36},
                                   {"cradiov3_b16_1440x1072", radio, 1440, 1072, 1}};
  for (const Case& c : cases)
    for (const Precision p : {Precision::F32, Precision::BF16}) {
      if (p == Precision::BF16 && !bf16) continue;
      benchmark::RegisterBenchmark(("vit/" + c.name + "/" + precisionName(p)).c_str(), BM_ViT, c.name, c.config,
                                   c.width, c.height, c.batch, p)
          ->Unit(benchmark::kMillisecond)
          ->MinTime(1.0)
          ->UseRealTime();
    }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
