// Renderer throughput at 1440 x 1080 with depth (SIMULATION.md "Speed": at least 150 frames/s on 2 cores), next
// to cv::warpPerspective alone on the same texture and machine, which is the practical bound. Each render
// benchmark reports its time relative to that bare warp as `x_warp`. Also: the per-trial texture perturbation, and
// the 3D mesh renderer (Embree ray casting, issue 42: at least 30 frames/s with depth and masks) on the poster as
// two quads and on a tabletop of objects with relief.
#include <benchmark/benchmark.h>

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "artvs/simulation/cluttered_scene.h"
#include "artvs/simulation/mesh_renderer.h"
#include "artvs/simulation/perturbation.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

const PosterScene& scene() {
  static const PosterScene s = loadPosterScene();
  return s;
}

double& warpSecondsPerFrame() {
  static double seconds = 0;
  return seconds;
}

// Texture -> image homography at the desired pose (the poster fills the frame: the warp's busiest case).
cv::Mat desiredHomographyInverse() {
  const CameraIntrinsics camera = simulationCamera();
  const Pose cMw = desiredCameraPose().inverse();
  const PosterScene& s = scene();
  const Eigen::Vector3d o = posterPointFromTexel(s, 0.5, 0.5);
  const Eigen::Vector3d a_col = posterPointFromTexel(s, 1.5, 0.5) - o, a_row = posterPointFromTexel(s, 0.5, 1.5) - o;
  Eigen::Matrix3d M, K;
  M << cMw.linear() * a_col, cMw.linear() * a_row, cMw * o;
  K << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  const Eigen::Matrix3d G = (K * M).inverse();
  cv::Mat g(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) g.at<double>(r, c) = G(r, c);
  return g;
}

template <typename Body>
void timeFrames(benchmark::State& state, Body&& body, double* seconds_per_frame) {
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) body();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  *seconds_per_frame = elapsed / static_cast<double>(state.iterations());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_WarpPerspectiveOnly(benchmark::State& state) {
  const cv::Mat map = desiredHomographyInverse();
  cv::Mat out(1080, 1440, CV_8UC3);
  timeFrames(
      state,
      [&] {
        cv::warpPerspective(scene().texture, out, map, out.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                            cv::BORDER_CONSTANT, cv::Scalar::all(128));
        benchmark::DoNotOptimize(out.data);
      },
      &warpSecondsPerFrame());
}

void renderAt(benchmark::State& state, const FrameRenderer& renderer, const Pose& wMc) {
  RenderedFrame frame;
  double seconds = 0;
  timeFrames(
      state,
      [&] {
        renderer.render(wMc, frame);
        benchmark::DoNotOptimize(frame.depth.data);
      },
      &seconds);
  if (warpSecondsPerFrame() > 0) state.counters["x_warp"] = seconds / warpSecondsPerFrame();
}

void renderAt(benchmark::State& state, const Pose& wMc) { renderAt(state, Renderer(scene(), simulationCamera()), wMc); }

void BM_RenderDesired(benchmark::State& state) { renderAt(state, desiredCameraPose()); }

void BM_RenderInitialPose(benchmark::State& state) {
  static const std::vector<InitialPose> poses = sampleInitialPoses();
  renderAt(state, poses[static_cast<size_t>(state.range(0))].wMc);
}

void BM_RenderAllocating(benchmark::State& state) {
  // render() returning a fresh frame each call, as a caller without buffer reuse sees it.
  const Renderer renderer(scene(), simulationCamera());
  double seconds = 0;
  timeFrames(
      state, [&] { benchmark::DoNotOptimize(renderer.render(desiredCameraPose()).image.data); }, &seconds);
  if (warpSecondsPerFrame() > 0) state.counters["x_warp"] = seconds / warpSecondsPerFrame();
}

// A cluttered scene (ROI mode): the ground to the horizon and five objects drawn over it. The servo loop's frame
// (colour and depth), and the ground-truth frame with every object's label, box and visible fraction.
void BM_RenderCluttered(benchmark::State& state) {
  static const ClutteredRenderer renderer(makeClutteredScene(3), simulationCamera());
  static const std::vector<InitialPose> poses = sampleInitialPoses();
  const Pose wMc = poses[static_cast<size_t>(state.range(0))].wMc;
  if (state.range(1) == 0) return renderAt(state, renderer, wMc);
  double seconds = 0;
  timeFrames(
      state, [&] { benchmark::DoNotOptimize(renderer.render(wMc).labels.data); }, &seconds);
  if (warpSecondsPerFrame() > 0) state.counters["x_warp"] = seconds / warpSecondsPerFrame();
}

// The poster scene as two quads (the planar renderer's scene), for the ratio of ray casting to the planar warp.
const MeshRenderer& posterMeshRenderer() {
  static const MeshRenderer renderer = [] {
    const PosterScene& s = scene();
    TexturedMesh ground = quadMesh({-50, -50, s.ground_z}, {100, 0, 0}, {0, 100, 0});
    const Eigen::Vector3d o = posterPointFromTexel(s, 0, 0);
    TexturedMesh poster =
        quadMesh(o, posterPointFromTexel(s, s.texture.cols, 0) - o, posterPointFromTexel(s, 0, s.texture.rows) - o);
    poster.texture = s.texture;
    poster.object_id = 2;
    return MeshRenderer({ground, poster}, simulationCamera());
  }();
  return renderer;
}

// A tabletop: a textured table, five bottle-like surfaces of revolution (48 profile points x 96 facets), two boxes
// and a sphere, about 50 000 triangles: more relief than a grasping scene needs.
const MeshRenderer& tabletopRenderer() {
  static const MeshRenderer renderer = [] {
    std::vector<TexturedMesh> meshes;
    TexturedMesh table = quadMesh({-0.6, -0.8, 0}, {1.2, 0, 0}, {0, 1.6, 0});
    table.texture = scene().texture;
    meshes.push_back(table);
    uint16_t id = 2;
    for (int b = 0; b < 5; ++b) {
      std::vector<Eigen::Vector2d> profile;
      for (int i = 0; i < 48; ++i) {
        const double z = 0.22 * i / 47.0;
        profile.emplace_back(z < 0.14 ? 0.035 : 0.035 - 0.022 * std::sin((z - 0.14) / 0.08 * M_PI / 2), z);
      }
      Pose wMo = Pose::Identity();
      wMo.translation() = Eigen::Vector3d(-0.15 + 0.08 * b, 0.12 * (b % 2) - 0.06, 0);
      TexturedMesh bottle = revolutionMesh(profile, 96, wMo);
      bottle.texture = scene().texture;
      bottle.object_id = id++;
      meshes.push_back(bottle);
    }
    for (int k = 0; k < 2; ++k) {
      Pose wMo = Pose::Identity();
      wMo.translation() = Eigen::Vector3d(0.12, -0.2 + 0.4 * k, 0);
      TexturedMesh box = boxMesh({0.10, 0.16, 0.06}, wMo);
      box.texture = scene().texture;
      box.object_id = id++;
      meshes.push_back(box);
    }
    TexturedMesh ball = sphereMesh({-0.2, 0.2, 0.05}, 0.05, 32, 64);
    ball.object_id = id;
    meshes.push_back(ball);
    return MeshRenderer(std::move(meshes), simulationCamera());
  }();
  return renderer;
}

// scene 0: the poster as two quads; 1: the tabletop. pose -1: the desired pose, else that benchmark pose.
void BM_RenderMesh(benchmark::State& state) {
  static const std::vector<InitialPose> poses = sampleInitialPoses();
  const MeshRenderer& renderer = state.range(0) == 0 ? posterMeshRenderer() : tabletopRenderer();
  state.counters["triangles"] = static_cast<double>(renderer.triangles());
  renderAt(state, renderer, state.range(1) < 0 ? desiredCameraPose() : poses[static_cast<size_t>(state.range(1))].wMc);
}

void BM_PerturbTexture(benchmark::State& state) {
  // Once per perturbed trial, on the default poster's 1948 x 1461 texture.
  Rng rng(7);
  for (auto _ : state) benchmark::DoNotOptimize(perturbTexture(scene().texture, rng).data);
}

}  // namespace

BENCHMARK(BM_WarpPerspectiveOnly)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_RenderDesired)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_RenderInitialPose)
    ->Arg(0)
    ->Arg(137)
    ->Arg(250)
    ->Arg(499)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);
BENCHMARK(BM_RenderAllocating)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);
BENCHMARK(BM_RenderCluttered)
    ->ArgNames({"pose", "truth"})
    ->Args({0, 0})
    ->Args({250, 0})
    ->Args({0, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

BENCHMARK(BM_RenderMesh)
    ->ArgNames({"scene", "pose"})
    ->Args({0, -1})
    ->Args({0, 250})
    ->Args({1, -1})
    ->Args({1, 250})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

BENCHMARK(BM_PerturbTexture)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

BENCHMARK_MAIN();
