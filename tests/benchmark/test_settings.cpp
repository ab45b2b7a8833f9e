#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "artvs/benchmark/method_factory.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/error.h"
#include "artvs/servoing/vit_methods.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {
std::string writeFile(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_settings_test";
  std::filesystem::create_directories(dir);
  const auto p = (dir / name).string();
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(SimSettings, EveryKeyIsApplied) {
  SimSettings s = {{"method", "artvs"},
                   {"label", "row"},
                   {"backbone", "builtin"},
                   {"trials", "100"},
                   {"first", "8"},
                   {"stride", "2"},
                   {"perturb", "true"},
                   {"overflow", "clip"},
                   {"seed", "7"},
                   {"clock", "fps:16.4"},
                   {"max_iterations", "99"},
                   {"gain", "0.1"},
                   {"matches", "30"},
                   {"tau", "0.3"},
                   {"grid", "5"},
                   {"size", "308"},
                   {"binning", "false"},
                   {"shard", "1/3"},
                   {"precision", "bf16"},
                   {"pos_interp", "official"},
                   {"align_score", "all"},
                   {"threads", "1"},
                   {"tiled_backbone", "builtin-centred"}};
  const SimRunConfig c = simRunConfigFrom(s);
  EXPECT_EQ(c.method.tiled_backbone, "builtin-centred");
  EXPECT_EQ(c.method.name, "artvs");
  EXPECT_EQ(c.label, "row");
  EXPECT_EQ(c.trials, 100);
  EXPECT_EQ(c.first, 8);
  EXPECT_EQ(c.stride, 2);
  EXPECT_TRUE(c.perturb);
  EXPECT_EQ(c.perturbation.overflow, Overflow::Clip);
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.trial.clock.mode, SimClock::Mode::Fps);
  EXPECT_DOUBLE_EQ(c.trial.clock.fps, 16.4);
  EXPECT_EQ(c.trial.max_iterations, 99);
  EXPECT_DOUBLE_EQ(c.trial.ibvs.gain, 0.1);
  EXPECT_EQ(c.method.max_matches, 30);
  EXPECT_DOUBLE_EQ(c.method.tau, 0.3);
  EXPECT_EQ(c.method.grid, 5);
  EXPECT_EQ(c.method.input_width, 308);
  EXPECT_EQ(c.method.input_height, 308);
  EXPECT_FALSE(c.method.binning);
  EXPECT_EQ(c.shard_index, 1);
  EXPECT_EQ(c.shard_count, 3);
  EXPECT_EQ(c.method.backbone_options.precision, Precision::BF16);
  EXPECT_EQ(c.method.backbone_options.pos_interp, PosInterp::Official);
  EXPECT_TRUE(c.method.align_all_buddies);
  EXPECT_EQ(c.method.backbone_options.threads, 1);
}

TEST(SimSettings, BadValuesAreErrors) {
  EXPECT_THROW(simRunConfigFrom({{"trials", "10"}}), Error);  // not a multiple of 4
  EXPECT_THROW(simRunConfigFrom({{"trials", "abc"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"clock", "fps:0"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"clock", "sometimes"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"overflow", "saturate"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "magic"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"stride", "0"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"shard", "3/3"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"size", "0x10"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"perturb", "maybe"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"gain", "nan"}}), Error);
}

TEST(SimSettings, YamlPresetRejectsUnknownKeys) {
  const auto good = writeFile("good.yaml", "method: orb\nclock: fps:22.4\nperturb: true\n");
  const SimRunConfig c = simRunConfigFrom(loadSimSettingsYaml(good));
  EXPECT_EQ(c.method.name, "orb");
  EXPECT_TRUE(c.perturb);
  EXPECT_DOUBLE_EQ(c.trial.clock.fps, 22.4);
  EXPECT_THROW(loadSimSettingsYaml(writeFile("bad.yaml", "method: orb\nlamda: 0.3\n")), Error);
  EXPECT_THROW(loadSimSettingsYaml(writeFile("nested.yaml", "method: {a: 1}\n")), Error);
  EXPECT_THROW(loadSimSettingsYaml(writeFile("broken.yaml", "method: [orb\n")), Error);
  EXPECT_THROW(loadSimSettingsYaml("/nonexistent/preset.yaml"), Error);
}

TEST(SimRunner, SelectionFirstStrideShard) {
  SimRunConfig c;
  c.trials = 500;
  c.stride = 5;
  EXPECT_EQ(selectTrialIndices(c).size(), 100u);
  EXPECT_EQ(selectTrialIndices(c)[1], 5);
  c.first = 20;
  c.stride = 1;
  EXPECT_EQ(selectTrialIndices(c).size(), 20u);
  c.shard_count = 3;
  c.shard_index = 2;
  const auto s = selectTrialIndices(c);
  EXPECT_EQ(s.front(), 2);
  EXPECT_EQ(s[1], 5);
  EXPECT_EQ(s.size(), 6u);
  c.indices = {17};
  c.shard_count = 1;
  c.shard_index = 0;
  EXPECT_EQ(selectTrialIndices(c), std::vector<int>{17});
  // Per-trial seeds do not depend on which other trials run.
  EXPECT_EQ(perturbationSeed(3, 17), perturbationSeed(3, 17));
  EXPECT_NE(perturbationSeed(3, 17), perturbationSeed(3, 18));
  EXPECT_NE(perturbationSeed(3, 17), methodSeed(3, 17));
}

TEST(SimSettings, EveryShippedPresetLoads) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(ARTVS_SOURCE_DIR) / "configs")) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    SimRunConfig c;
    ASSERT_NO_THROW(c = simRunConfigFrom(loadSimSettingsYaml(e.path().string()))) << e.path();
    EXPECT_FALSE(c.label.empty()) << e.path();
    EXPECT_EQ(c.trial.clock.mode, SimClock::Mode::Fps) << e.path();
    EXPECT_EQ(c.perturb, e.path().stem().string().find("perturbed") != std::string::npos) << e.path();
  }
  EXPECT_GE(n, 18);
}

TEST(MethodFactory, TiledBackboneIsForArtVsOnly) {
  MethodConfig c;
  c.name = "vitvs";
  c.tiled_backbone = "builtin-centred";
  EXPECT_THROW(MethodFactory{c}, Error);
  c.name = "artvs";
  EXPECT_NO_THROW(MethodFactory{c});
  c.tiled_backbone = "no-such-backbone-folder/";
  EXPECT_THROW(MethodFactory{c}, Error);
}

TEST(MethodFactory, BuiltinArtVsTilesDefaultToCentredHistograms) {
  MethodConfig c;
  c.name = "artvs";
  EXPECT_EQ(tiledBackboneFor(c), "builtin-centred");
  c.backbone = "some/checkpoint";
  EXPECT_EQ(tiledBackboneFor(c), "some/checkpoint");
  c.backbone = "builtin";
  c.tiled_backbone = "builtin";  // the plain tiles stay reachable
  EXPECT_EQ(tiledBackboneFor(c), "builtin");

  PosterScene scene;  // only the oracle reads the scene
  scene.texture = cv::Mat(60, 80, CV_8UC3, cv::Scalar(90, 120, 150));
  const auto methodOf = [&](const MethodConfig& config) {
    const MethodFactory factory(config);
    return factory.make(scene, simulationCamera());
  };
  c.tiled_backbone.clear();
  auto m = methodOf(c);
  const auto* art = dynamic_cast<const ArtVsMethod*>(m.get());
  ASSERT_NE(art, nullptr);
  EXPECT_EQ(art->coarseBackbone().name(), "builtin");
  EXPECT_EQ(art->tiledBackbone().name(), "builtin-centred");
  c.tiled_backbone = "builtin";
  m = methodOf(c);
  EXPECT_EQ(dynamic_cast<const ArtVsMethod&>(*m).tiledBackbone().name(), "builtin");
}
