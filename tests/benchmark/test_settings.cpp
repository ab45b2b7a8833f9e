#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/error.h"
#include "artvs/servoing/method_factory.h"
#include "artvs/simulation/oracle_method.h"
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
  EXPECT_EQ(c.method.method, "artvs");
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
  EXPECT_EQ(c.method.vit.matches, 30);
  EXPECT_EQ(c.method.classical.matches, 30);
  EXPECT_DOUBLE_EQ(c.method.vit.tau, 0.3);
  EXPECT_EQ(c.method.vit.grid, 5);
  EXPECT_EQ(c.method.vit.size, cv::Size(308, 308));
  EXPECT_EQ(c.method.vit.binning, Binning::None);
  EXPECT_EQ(c.shard_index, 1);
  EXPECT_EQ(c.shard_count, 3);
  EXPECT_EQ(c.method.backbone_options.precision, Precision::BF16);
  EXPECT_EQ(c.method.backbone_options.pos_interp, PosInterp::Official);
  EXPECT_EQ(c.method.vit.align_score, AlignmentScore::AllBestBuddies);
  EXPECT_EQ(c.method.backbone_options.threads, 1);
}

// docs/options.md is the one page that lists every option: each settings key has its row there (as the first cell,
// in backquotes), and the page names no key the settings layer does not know.
TEST(SimSettings, OptionsPageNamesEveryKey) {
  std::ifstream in(std::filesystem::path(ARTVS_SOURCE_DIR) / "docs" / "options.md");
  ASSERT_TRUE(in) << "docs/options.md missing";
  std::set<std::string> rows;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("| `", 0) == 0) rows.insert(line.substr(3, line.find('`', 3) - 3));
  std::set<std::string> keys;
  for (const auto& [key, help] : simSettingKeys()) {
    keys.insert(key);
    EXPECT_TRUE(rows.count(key)) << "docs/options.md has no row for '" << key << "'";
  }
  for (const std::string& row : rows)
    EXPECT_TRUE(keys.count(row)) << "docs/options.md names unknown key '" << row << "'";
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
  EXPECT_THROW(simRunConfigFrom({{"phase", "fine"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "orb"}, {"phase", "tiled"}}), Error);  // artvs only
  EXPECT_THROW(simRunConfigFrom({{"matches", "3"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"tau", "1.5"}}), Error);
}

TEST(SimSettings, NewMethodKeysReachTheParameterStructs) {
  const SimRunConfig c = simRunConfigFrom({{"method", "artvs"},
                                           {"phase", "tiled"},
                                           {"preserve_aspect", "true"},
                                           {"min_matches", "6"},
                                           {"align_matches", "40"},
                                           {"ratio", "0.7"}});
  EXPECT_EQ(c.method.vit.phase, Phase::Tiled);
  EXPECT_TRUE(c.method.vit.preserve_aspect);
  EXPECT_EQ(c.method.vit.min_matches, 6);
  EXPECT_EQ(c.method.vit.align_matches, 40);
  EXPECT_DOUBLE_EQ(c.method.classical.ratio, 0.7);
}

TEST(SimSettings, AlignmentBundleDefaultsByBackboneAndSingleKeysAdjustIt) {
  // The built-in backbones default to the fine alignment at 1024, rescored and depth-rectified, checkpoints to the
  // paper's quarter turns.
  for (const char* builtin : {"builtin", "builtin-centred"}) {
    const VitMethodParams v = simRunConfigFrom({{"method", "artvs"}, {"backbone", builtin}}).method.vit;
    EXPECT_EQ(v.align_spacing, 30) << builtin;
    EXPECT_EQ(v.align_score, AlignmentScore::Consistent) << builtin;
    EXPECT_TRUE(v.align_refine) << builtin;
    EXPECT_EQ(v.align_size, 1024) << builtin;
    EXPECT_EQ(v.align_rescore, 3) << builtin;
    EXPECT_TRUE(v.align_rectify) << builtin;
  }
  EXPECT_FALSE(simRunConfigFrom({{"method", "artvs"}, {"alignment", "fine-1024-rescored"}}).method.vit.align_rectify);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"alignment", "fine-1024"}}).method.vit.align_rescore, 0);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"align_rescore", "0"}}).method.vit.align_rescore, 0);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"alignment", "fine"}}).method.vit.align_size, 512);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}}).method.vit.align_spacing, 30);  // builtin is the default
  const VitMethodParams dino = simRunConfigFrom({{"method", "artvs"}, {"backbone", "/weights/dinov2"}}).method.vit;
  EXPECT_EQ(dino.align_spacing, 90);
  EXPECT_EQ(dino.align_score, AlignmentScore::SelectedPairs);
  EXPECT_FALSE(dino.align_refine);
  EXPECT_EQ(dino.align_size, 0);
  EXPECT_EQ(dino.align_rescore, 0);
  EXPECT_FALSE(dino.align_rectify);
  const VitMethodParams paper = simRunConfigFrom({{"method", "artvs"}, {"alignment", "paper"}}).method.vit;
  EXPECT_EQ(paper.align_spacing, 90);
  EXPECT_EQ(paper.align_score, AlignmentScore::SelectedPairs);
  // Single keys apply over the bundle, whatever their order in the map.
  const VitMethodParams mixed = simRunConfigFrom({{"method", "artvs"},
                                                  {"alignment", "fine"},
                                                  {"align_spacing", "45"},
                                                  {"align_score", "all"},
                                                  {"match_filter", "homography"},
                                                  {"filter_tolerance", "0.5"}})
                                    .method.vit;
  EXPECT_EQ(mixed.align_spacing, 45);
  EXPECT_EQ(mixed.align_score, AlignmentScore::AllBestBuddies);
  EXPECT_TRUE(mixed.align_refine);
  EXPECT_EQ(mixed.match_filter, MatchFilter::Homography);
  EXPECT_DOUBLE_EQ(mixed.filter_tolerance, 0.5);
  // Subpixel refinement of the tiled matches: on for the built-in backbones unless a key turns it off.
  EXPECT_TRUE(simRunConfigFrom({{"method", "artvs"}}).method.vit.refine_matches);
  EXPECT_FALSE(simRunConfigFrom({{"method", "artvs"}, {"refine_matches", "false"}}).method.vit.refine_matches);
  EXPECT_FALSE(simRunConfigFrom({{"method", "artvs"}, {"backbone", "/weights/dinov2"}}).method.vit.refine_matches);
  // The robust IBVS law: the default of ART-VS on the built-in backbones only; the paper's plain law for ViT-VS,
  // checkpoints (the paper's method) and the classical rows, and a key overrides it either way.
  EXPECT_TRUE(simRunConfigFrom({{"method", "artvs"}}).trial.ibvs.robust);
  EXPECT_TRUE(simRunConfigFrom({{"method", "artvs"}, {"backbone", "builtin-centred"}}).trial.ibvs.robust);
  EXPECT_FALSE(simRunConfigFrom({{"method", "vitvs"}, {"backbone", "builtin-centred"}}).trial.ibvs.robust);
  EXPECT_TRUE(simRunConfigFrom({{"method", "vitvs"}, {"robust_control", "true"}}).trial.ibvs.robust);
  EXPECT_FALSE(simRunConfigFrom({{"method", "artvs"}, {"robust_control", "false"}}).trial.ibvs.robust);
  EXPECT_FALSE(simRunConfigFrom({{"method", "artvs"}, {"backbone", "/weights/dinov2"}}).trial.ibvs.robust);
  EXPECT_TRUE(simRunConfigFrom({{"method", "artvs"}, {"backbone", "/weights/dinov2"}, {"robust_control", "true"}})
                  .trial.ibvs.robust);
  EXPECT_FALSE(simRunConfigFrom({{"method", "orb"}}).trial.ibvs.robust);
  EXPECT_FALSE(simRunConfigFrom({{"method", "oracle"}}).trial.ibvs.robust);
  // What its weights come from: the model's residual for ART-VS on the built-in backbones, the error norms
  // elsewhere, and a key overrides it.
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}}).trial.ibvs.robust_residual, RobustResidual::Model);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"robust_residual", "error"}}).trial.ibvs.robust_residual,
            RobustResidual::Error);
  EXPECT_EQ(simRunConfigFrom({{"method", "vitvs"}}).trial.ibvs.robust_residual, RobustResidual::Error);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"backbone", "/weights/dinov2"}}).trial.ibvs.robust_residual,
            RobustResidual::Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"robust_residual", "median"}}), Error);
  // The coarse fallback: 512 for ART-VS on the built-in backbones, off for ViT-VS, checkpoints, or when named 0.
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}}).method.vit.coarse_fallback_size, 512);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"backbone", "builtin-centred"}}).method.vit.coarse_fallback_size,
            512);
  EXPECT_EQ(simRunConfigFrom({{"method", "vitvs"}}).method.vit.coarse_fallback_size, 0);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"backbone", "/weights/dinov2"}}).method.vit.coarse_fallback_size,
            0);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}, {"coarse_fallback_size", "0"}}).method.vit.coarse_fallback_size, 0);
  EXPECT_EQ(simRunConfigFrom({{"method", "artvs"}}).method.vit.coarse_fallback_after, 200);
  // Its keys, checked like the others.
  const VitMethodParams fb =
      simRunConfigFrom({{"method", "artvs"}, {"coarse_fallback_size", "768"}, {"coarse_fallback_after", "150"}})
          .method.vit;
  EXPECT_EQ(fb.coarse_fallback_size, 768);
  EXPECT_EQ(fb.coarse_fallback_after, 150);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"coarse_fallback_after", "0"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"coarse_fallback_size", "-512"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"alignment", "finest"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"align_spacing", "7"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"align_size", "-16"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"match_filter", "fundamental"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"filter_tolerance", "0"}}), Error);
}

TEST(SimSettings, YamlPresetRejectsUnknownKeys) {
  const auto good = writeFile("good.yaml", "method: orb\nclock: fps:22.4\nperturb: true\n");
  const SimRunConfig c = simRunConfigFrom(loadSimSettingsYaml(good));
  EXPECT_EQ(c.method.method, "orb");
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
    EXPECT_EQ(c.perturb, e.path().stem().string().find("perturbed") != std::string::npos) << e.path();
    if (e.path().stem() == "artvs-builtin-roi") {  // issue 26's ROI row, not a Table I row: its own scene
      EXPECT_TRUE(c.method.vit.roi);
      EXPECT_EQ(c.scene, "cluttered");
      EXPECT_EQ(c.roi_tracker, "flow");
      continue;
    }
    if (e.path().stem() == "artvs-builtin-multirate") {  // issue 45: the camera clock, not a Table I row
      EXPECT_EQ(c.trial.clock.mode, SimClock::Mode::Camera);
      EXPECT_EQ(c.trial.clock.cost_s, 0.72);
      EXPECT_EQ(c.trial.loop, TrialConfig::Loop::MultiRate);
      EXPECT_EQ(c.trial.ibvs.gain, 2.0);
      EXPECT_EQ(c.trial.ibvs.ema_alpha, 0.4);
      EXPECT_TRUE(c.method.vit.tile_schedule);  // the seeded first tiled pass: the law waits for it at the switch
      EXPECT_EQ(c.method.vit.tile_schedule_params.share, 0.08);  // the lean schedule measured for it
      EXPECT_EQ(c.method.vit.tile_schedule_params.full_every, 20);
      continue;
    }
    EXPECT_EQ(c.trial.clock.mode, SimClock::Mode::Fps) << e.path();  // Table I rows run at the paper's FPS
    EXPECT_EQ(c.trial.loop, TrialConfig::Loop::Synchronous) << e.path();
    EXPECT_FALSE(c.method.vit.tile_schedule) << e.path();  // the paper's all-tiles pass
  }
  EXPECT_GE(n, 19);
}

// Issue 45's keys: the multi-rate loop needs the camera clock, the smoothing weight lies in (0, 1].
TEST(SimSettings, MultiRateLoopAndSmoothingKeys) {
  SimRunConfig c = simRunConfigFrom({{"clock", "camera:15"},
                                     {"loop", "multirate"},
                                     {"ema_alpha", "0.4"},
                                     {"tile_schedule", "true"},
                                     {"track_min_points", "8"},
                                     {"track_fb_error", "0.5"},
                                     {"method_cost", "0.72"}});
  EXPECT_EQ(c.trial.loop, TrialConfig::Loop::MultiRate);
  EXPECT_EQ(c.trial.ibvs.ema_alpha, 0.4);
  EXPECT_TRUE(c.method.vit.tile_schedule);
  EXPECT_DOUBLE_EQ(c.method.vit.tile_schedule_params.share, 1.0 / 6);  // the defaults
  EXPECT_EQ(c.method.vit.tile_schedule_params.full_every, 10);
  const SimRunConfig lean = simRunConfigFrom(
      {{"method", "artvs"}, {"tile_schedule", "true"}, {"tile_share", "0.08"}, {"tile_full_every", "20"}});
  EXPECT_EQ(lean.method.vit.tile_schedule_params.share, 0.08);
  EXPECT_EQ(lean.method.vit.tile_schedule_params.full_every, 20);
  EXPECT_EQ(trialToJson(TrialResult{}, lean, 0)["tile_share"], 0.08);
  EXPECT_EQ(trialToJson(TrialResult{}, lean, 0)["tile_full_every"], 20);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"tile_share", "1.5"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"tile_full_every", "0"}}), Error);
  EXPECT_EQ(c.trial.tracking.min_points, 8);
  EXPECT_EQ(c.trial.tracking.lk.max_fb_error_px, 0.5);
  EXPECT_EQ(simRunConfigFrom({{"clock", "camera"}, {"loop", "sync"}}).trial.loop, TrialConfig::Loop::Synchronous);
  EXPECT_THROW(simRunConfigFrom({{"loop", "multirate"}}), Error);  // the fixed clock
  EXPECT_THROW(simRunConfigFrom({{"clock", "camera"}, {"loop", "fast"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"ema_alpha", "0"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"ema_alpha", "1.5"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"clock", "camera"}, {"loop", "multirate"}, {"track_min_points", "0"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"clock", "camera"}, {"loop", "multirate"}, {"scene", "cluttered"}, {"roi", "true"}}),
               Error);
}

TEST(MethodFactory, TiledBackboneIsForArtVsOnly) {
  MethodConfig c;
  c.method = "vitvs";
  c.tiled_backbone = "builtin-centred";
  EXPECT_THROW(MethodFactory{c}, Error);
  c.method = "artvs";
  EXPECT_NO_THROW(MethodFactory{c});
  c.tiled_backbone = "no-such-backbone-folder/";
  EXPECT_THROW(MethodFactory{c}, Error);
}

TEST(MethodFactory, BuiltinArtVsTilesDefaultToCentredHistograms) {
  MethodConfig c;
  c.method = "artvs";
  EXPECT_EQ(tiledBackboneFor(c), "builtin-centred");
  c.backbone = "some/checkpoint";
  EXPECT_EQ(tiledBackboneFor(c), "some/checkpoint");
  c.backbone = "builtin";
  c.tiled_backbone = "builtin";  // the plain tiles stay reachable
  EXPECT_EQ(tiledBackboneFor(c), "builtin");

  c.tiled_backbone.clear();
  auto m = makeMethod(c);
  EXPECT_EQ(m->describe().backbones, (std::vector<std::string>{"builtin", "builtin-centred"}));
  c.tiled_backbone = "builtin";
  EXPECT_EQ(makeMethod(c)->describe().backbones, (std::vector<std::string>{"builtin", "builtin"}));
}

// Every shipped preset builds its method without a scene (the oracle needs the simulator's makers); the ones whose
// backbone is a checkpoint that is not here fail at the backbone, with its name, not earlier.
TEST(MethodFactory, BuildsEveryPresetsMethodWithoutAScene) {
  int built = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(ARTVS_SOURCE_DIR) / "configs")) {
    if (e.path().extension() != ".yaml") continue;
    MethodConfig mc = simRunConfigFrom(loadSimSettingsYaml(e.path().string())).method;
    if (mc.backbone != "builtin" && mc.backbone != "builtin-centred") {
      try {
        makeMethod(mc);
      } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find(mc.backbone), std::string::npos) << err.what();
      }
      mc.backbone = "builtin";  // the same method on the built-in backbone, at its own native size
      mc.vit.size = {0, 0};
      mc.backbone_options.pos_interp.reset();
      mc.backbone_options.precision = defaultPrecision(mc);  // the checkpoint's may be the machine's bf16
    }
    const std::unique_ptr<ServoMethod> m = makeMethod(mc);
    const MethodDescription about = m->describe();
    EXPECT_EQ(about.name, mc.method) << e.path();
    EXPECT_EQ(about.backbones.size(), mc.method == "artvs" ? 2u : mc.method == "vitvs" ? 1u : 0u) << e.path();
    ++built;
  }
  EXPECT_GE(built, 18);
  MethodConfig oracle;
  oracle.method = "oracle";
  EXPECT_THROW(makeMethod(oracle), Error);  // not without the simulator
  PosterScene scene;
  scene.texture = cv::Mat(60, 80, CV_8UC3, cv::Scalar(90, 120, 150));
  EXPECT_EQ(MethodFactory(oracle, simulationMethods(scene, simulationCamera())).make()->name(), "oracle");
}

TEST(MethodFactory, StartPhaseIsAParameterAndDescribed) {
  MethodConfig c;
  c.vit.phase = Phase::Tiled;
  EXPECT_EQ(makeMethod(c)->describe().phase, Phase::Tiled);
  c.vit.phase = Phase::Coarse;
  EXPECT_EQ(makeMethod(c)->describe().phase, Phase::Coarse);
  c.method = "vitvs";
  c.vit.phase = Phase::Tiled;
  EXPECT_THROW(makeMethod(c), Error);
}
