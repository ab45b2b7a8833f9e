// Built-in backbone speed: the coarse pass (one 256 x 256 image) and the tiled pass (a batch of 36 tiles of
// 256 x 256), fast sparse evaluation next to the reference full-blur implementation in the same binary. Each fast
// benchmark reports `x_ref`, its speed-up over the reference case run just before it.
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "artvs/backbone/builtin_backbone.h"

using namespace artvs;

namespace {

// Smoothed noise: textured everywhere, like the poster views (the timing does not depend on the content).
std::vector<cv::Mat> tiles(int n) {
  std::vector<cv::Mat> out;
  cv::RNG rng(7);
  for (int i = 0; i < n; ++i) {
    cv::Mat img(256, 256, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 255);
    cv::GaussianBlur(img, img, cv::Size(), 1.5);
    out.push_back(img);
  }
  return out;
}

double& referenceSeconds(int batch) {
  static double single = 0, tiled = 0;
  return batch == 1 ? single : tiled;
}

void run(benchmark::State& state, bool reference, int threads = 0) {
  const int batch = static_cast<int>(state.range(0));
  BuiltinBackboneParams p;
  p.reference = reference;
  BackboneOptions options;
  options.threads = threads;
  auto b = makeBuiltinBackbone(p, options);
  const std::vector<cv::Mat> images = tiles(batch);
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(b->extract(images, {256, 256}));
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  seconds /= static_cast<double>(state.iterations());
  state.counters["ms_per_image"] = 1e3 * seconds / batch;
  if (reference) referenceSeconds(batch) = seconds;
  else if (referenceSeconds(batch) > 0) state.counters["x_ref"] = referenceSeconds(batch) / seconds;
}

void BM_BuiltinReference(benchmark::State& state) { run(state, true); }
void BM_BuiltinFast(benchmark::State& state) { run(state, false); }
// threads = 1: the single-threaded-equivalent cost, and the parallel speed-up on a loaded machine.
void BM_BuiltinFastSerial(benchmark::State& state) { run(state, false, 1); }

}  // namespace

BENCHMARK(BM_BuiltinReference)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime();
BENCHMARK(BM_BuiltinFast)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime();
BENCHMARK(BM_BuiltinReference)->Arg(36)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_BuiltinFast)->Arg(36)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime();
BENCHMARK(BM_BuiltinFastSerial)->Arg(36)->Unit(benchmark::kMillisecond)->MinTime(0.5)->UseRealTime();

BENCHMARK_MAIN();
