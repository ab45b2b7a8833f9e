// Cluttered-scene trials in ROI mode (issue 26): the tracking feeds every iteration a box, the records say so, and a
// trial replays from its seed and index.
#include <gtest/gtest.h>

#include <filesystem>

#include "artvs/benchmark/sim_settings.h"
#include "artvs/benchmark/tracking_benchmark.h"
#include "artvs/core/error.h"

using namespace artvs;

namespace {

bool haveImages() { return std::filesystem::exists(ClutterParams{}.object_image); }

SimRunConfig roiConfig(bool roi) {
  SimSettings s = {{"method", "artvs"},    {"backbone", "builtin"},         {"tiled_backbone", "builtin-centred"},
                   {"scene", "cluttered"}, {"roi", roi ? "true" : "false"}, {"roi_tracker", "flow"},
                   {"clock", "fixed"},     {"max_iterations", "12"}};
  return simRunConfigFrom(s);
}

}  // namespace

TEST(RoiTrials, TrackedBoxesFeedTheMethodAndTheTrialReplays) {
  if (!haveImages()) GTEST_SKIP() << "visp-images-data not installed";
  const SimRunConfig config = roiConfig(true);
  const SimTrials trials(config);
  const TrialResult a = trials.run(0), b = trials.run(0);
  EXPECT_EQ(a.iterations, 12);
  EXPECT_EQ(a.roi_lost_iterations, 0);  // the detector found the target after the roll, the tracker kept it
  EXPECT_EQ(a.skipped_iterations, 0);
  EXPECT_GT(a.track_s, 0.0);
  EXPECT_EQ(a.et_cm, b.et_cm);  // replay: the same scene, path and draws
  EXPECT_EQ(a.rotation_deg, b.rotation_deg);
  const nlohmann::json j = trials.record(a);
  EXPECT_EQ(j["scene"], "cluttered");
  EXPECT_EQ(j["roi"], true);
  EXPECT_EQ(j["roi_tracker"], "flow");
  EXPECT_EQ(j["roi_detector"], "builtin");
  EXPECT_EQ(j["roi_lost_iterations"], 0);
  // The full-image row of the same trial: another method run, the same scene.
  const SimTrials full(roiConfig(false));
  const TrialResult f = full.run(0);
  EXPECT_EQ(full.record(f)["roi"], false);
  EXPECT_FALSE(full.record(f).contains("roi_tracker"));
  EXPECT_EQ(f.track_s, 0.0);
  EXPECT_EQ(f.et0_cm, a.et0_cm);
}

TEST(RoiTrials, SettingsThatCannotWorkAreErrors) {
  auto expectError = [](SimSettings s, const std::string& part) {
    try {
      simRunConfigFrom(s);
      ADD_FAILURE() << "accepted (expected '" << part << "')";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  // The ROI mode alone is a valid setting (a robot's, a script's); a simulated run of it needs the cluttered scene.
  EXPECT_TRUE(simRunConfigFrom({{"method", "artvs"}, {"roi", "true"}}).method.vit.roi);
  try {
    SimTrials trials(simRunConfigFrom({{"method", "artvs"}, {"roi", "true"}}));
    ADD_FAILURE() << "a poster-scene run in ROI mode was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--roi needs --scene cluttered"), std::string::npos) << e.what();
  }
  expectError({{"method", "orb"}, {"scene", "cluttered"}, {"roi", "true"}}, "vitvs and artvs");
  expectError({{"method", "artvs"}, {"scene", "cluttered"}, {"perturb", "true"}}, "no --perturb");
  expectError({{"method", "artvs"}, {"scene", "table"}}, "poster, cluttered or tabletop");
  expectError({{"method", "artvs"}, {"scene", "cluttered"}, {"roi", "true"}, {"roi_tracker", "lighttrack"}},
              "csrt, kcf, mil or flow");
  expectError({{"method", "artvs"}, {"scene", "cluttered"}, {"roi", "true"}, {"roi_detector", "sam3"}}, "builtin");
}

TEST(TrackingBenchmark, OracleStartsExactAndRecordsEveryFrame) {
  if (!haveImages()) GTEST_SKIP() << "visp-images-data not installed";
  TrackingBenchConfig c;
  c.frames = 6;
  c.trackers = {"flow", "kcf"};
  c.detectors = {"oracle"};
  for (int index : {0, 1}) {
    const TrackingInstance inst = trackingInstance(c, index);
    EXPECT_EQ(inst.path, index == 0 ? "approach" : "wander");
    ASSERT_EQ(inst.wMc.size(), 6u);
    const auto records = runTrackingInstance(c, index, oracleDetectorFactory());
    ASSERT_EQ(records.size(), 2u);
    for (const auto& r : records) {
      const auto iou = r["iou"].get<std::vector<double>>();
      ASSERT_EQ(static_cast<int>(iou.size()), r["scored_frames"].get<int>());
      ASSERT_FALSE(iou.empty());
      EXPECT_DOUBLE_EQ(iou.front(), 1.0) << r["tracker"];  // frame 0: the oracle's own box
      EXPECT_GE(r["detector_calls"].get<int>(), 1);
      EXPECT_EQ(r["detector_calls"].get<int>(), 1 + r["redetections"].get<int>());
      if (r["tracker"] == "flow") {  // six frames along a whole path: big steps, which the flow tracker follows
        for (double v : iou) EXPECT_GT(v, 0.2);
      }
    }
  }
  const std::string table = trackingTable(runTrackingInstance(c, 0, oracleDetectorFactory()));
  EXPECT_NE(table.find("| oracle | flow | 1 | 6 | "), std::string::npos) << table;
  EXPECT_THROW(runTrackingInstance(c, 0,
                                   [](const std::string&, const ClutteredFrame&, int, std::function<cv::Rect2d()>)
                                       -> std::shared_ptr<TargetDetector> { throw Error("no such detector"); }),
               Error);
}
