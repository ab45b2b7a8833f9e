// The camera clock's settings and records, and the precision the settings layer chooses when none is named.
#include <gtest/gtest.h>

#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/error.h"
#include "artvs/engine/machine_precision.h"

using namespace artvs;

TEST(CameraClockSettings, MethodCostNeedsTheCameraClock) {
  const SimRunConfig c = simRunConfigFrom({{"clock", "camera:15"}, {"method_cost", "0.72"}});
  EXPECT_EQ(c.trial.clock.mode, SimClock::Mode::Camera);
  EXPECT_EQ(c.trial.clock.fps, 15.0);
  EXPECT_EQ(c.trial.clock.cost_s, 0.72);
  EXPECT_LT(simRunConfigFrom({{"clock", "camera"}}).trial.clock.cost_s, 0);  // measured by default
  EXPECT_LT(simRunConfigFrom({{"clock", "camera"}, {"method_cost", "measured"}}).trial.clock.cost_s, 0);
  EXPECT_THROW(simRunConfigFrom({{"method_cost", "0.72"}}), Error);  // the fixed clock has no cost
  EXPECT_THROW(simRunConfigFrom({{"clock", "fps:2"}, {"method_cost", "0.72"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"clock", "camera"}, {"method_cost", "-0.1"}}), Error);
}

// ART-VS's coarse phase can be charged its own cost (one native-resolution pass, not the tiled pass's 36).
TEST(CameraClockSettings, CoarseCostIsForTheTwoPhaseMethodOnTheCameraClock) {
  const SimRunConfig c =
      simRunConfigFrom({{"method", "artvs"}, {"clock", "camera"}, {"method_cost", "0.72"}, {"coarse_cost", "0.025"}});
  EXPECT_EQ(c.trial.clock.coarse_cost_s, 0.025);
  EXPECT_EQ(c.trial.clock.cost(1.0, true), 0.025);
  EXPECT_EQ(c.trial.clock.cost(1.0, false), 0.72);
  // A scheduled tiled pass is charged its share of the given full pass; the coarse cost and a measured cost are not.
  EXPECT_DOUBLE_EQ(c.trial.clock.cost(1.0, false, 0.5), 0.36);
  EXPECT_EQ(c.trial.clock.cost(1.0, true, 0.5), 0.025);
  EXPECT_EQ(simRunConfigFrom({{"clock", "camera"}}).trial.clock.cost(1.5, false, 0.5), 1.5);
  EXPECT_EQ(trialToJson(TrialResult{}, c, 0)["coarse_cost"], 0.025);
  EXPECT_LT(simRunConfigFrom({{"method", "artvs"}, {"clock", "camera"}}).trial.clock.coarse_cost_s, 0);
  EXPECT_FALSE(trialToJson(TrialResult{}, simRunConfigFrom({{"method", "artvs"}, {"clock", "camera"}}), 0)
                   .contains("coarse_cost"));
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"coarse_cost", "0.025"}}), Error);  // fixed clock
  EXPECT_THROW(simRunConfigFrom({{"method", "orb"}, {"clock", "camera"}, {"coarse_cost", "0.025"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"method", "artvs"}, {"clock", "camera"}, {"coarse_cost", "-1"}}), Error);
}

// The camera clock's fields are in its records only: a record of the other clocks keeps exactly its keys.
TEST(CameraClockSettings, RecordsNameTheCostAndSimulatedTime) {
  TrialResult r;
  r.sim_time_s = 21.6;
  r.goal_time_s = 14.4;
  r.latency_s = 0.747;
  r.frames = 325;
  for (const char* clock : {"fixed", "wall", "fps:1.4"}) {
    const nlohmann::json j = trialToJson(r, simRunConfigFrom({{"clock", clock}}), 0);
    for (const char* key : {"method_cost", "sim_time_s", "goal_time_s", "latency_s", "frames"})
      EXPECT_FALSE(j.contains(key)) << clock << " " << key;
  }
  const nlohmann::json given = trialToJson(r, simRunConfigFrom({{"clock", "camera"}, {"method_cost", "0.72"}}), 0);
  EXPECT_EQ(given["clock"], "camera:15");
  EXPECT_EQ(given["method_cost"], 0.72);
  EXPECT_EQ(given["sim_time_s"], 21.6);
  EXPECT_EQ(given["goal_time_s"], 14.4);
  EXPECT_EQ(given["latency_s"], 0.747);
  EXPECT_EQ(given["frames"], 325);
  EXPECT_EQ(trialToJson(r, simRunConfigFrom({{"clock", "camera:30"}}), 0)["method_cost"], "measured");
}

// The built-in backbones compute in f32 whatever the machine, and their records stay as they were; a checkpoint
// gets the machine's precision unless one is named, and its record names the precision used.
TEST(MachinePrecisionSettings, OnlyViTCheckpointsTakeTheMachinesPrecision) {
  for (const char* backbone : {"builtin", "builtin-centred"}) {
    for (const char* method : {"artvs", "vitvs"}) {
      const SimRunConfig c = simRunConfigFrom({{"method", method}, {"backbone", backbone}});
      EXPECT_EQ(c.method.backbone_options.precision, Precision::F32) << method << " " << backbone;
      EXPECT_FALSE(trialToJson(TrialResult{}, c, 0).contains("precision")) << method << " " << backbone;
    }
  }
  EXPECT_FALSE(trialToJson(TrialResult{}, simRunConfigFrom({{"method", "orb"}}), 0).contains("precision"));
  MethodConfig checkpoint;
  checkpoint.method = "artvs";
  checkpoint.backbone = "/models/dinov3_s16";
  EXPECT_TRUE(usesVitEngine(checkpoint));
  EXPECT_EQ(defaultPrecision(checkpoint), machinePrecision());
  checkpoint.tiled_backbone = "builtin";  // the built-in refuses bf16: both stay f32
  EXPECT_TRUE(usesVitEngine(checkpoint));
  EXPECT_EQ(defaultPrecision(checkpoint), Precision::F32);
  MethodConfig builtin_coarse;
  builtin_coarse.backbone = "builtin";
  builtin_coarse.tiled_backbone = "/models/dinov3_s16";
  EXPECT_TRUE(usesVitEngine(builtin_coarse));
  EXPECT_EQ(defaultPrecision(builtin_coarse), Precision::F32);
  MethodConfig named = checkpoint;
  named.tiled_backbone.clear();
  named.backbone_options.precision = Precision::F32;  // what the settings layer does with precision f32
  SimRunConfig run;
  run.method = named;
  EXPECT_EQ(trialToJson(TrialResult{}, run, 0)["precision"], "f32");
  run.method.backbone_options.precision = Precision::BF16;
  EXPECT_EQ(trialToJson(TrialResult{}, run, 0)["precision"], "bf16");
}
