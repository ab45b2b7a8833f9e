#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "artvs/benchmark/report.h"
#include "artvs/core/error.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/trial.h"

using namespace artvs;

TEST(Report, WilsonIntervalKnownValues) {
  // Reference values of the Wilson score interval at z = 1.96 (e.g. statsmodels proportion_confint method="wilson").
  auto [lo, hi] = wilsonInterval(477, 500);
  EXPECT_NEAR(lo, 0.93192, 1e-4);
  EXPECT_NEAR(hi, 0.96915, 1e-4);
  std::tie(lo, hi) = wilsonInterval(0, 10);
  EXPECT_NEAR(lo, 0.0, 1e-12);
  EXPECT_NEAR(hi, 0.27753, 1e-4);
  std::tie(lo, hi) = wilsonInterval(10, 10);
  EXPECT_NEAR(lo, 0.72247, 1e-4);
  EXPECT_NEAR(hi, 1.0, 1e-12);
  // All or none converged: the interval ends exactly at the observed rate (no rounding just past it).
  for (int n = 1; n <= 600; ++n) {
    ASSERT_EQ(wilsonInterval(n, n).second, 1.0) << n;
    ASSERT_EQ(wilsonInterval(0, n).first, 0.0) << n;
    const int k = n / 3;
    std::tie(lo, hi) = wilsonInterval(k, n);
    ASSERT_LE(lo, static_cast<double>(k) / n) << k << "/" << n;
    ASSERT_GE(hi, static_cast<double>(k) / n) << k << "/" << n;
  }
  std::tie(lo, hi) = wilsonInterval(0, 0);
  EXPECT_EQ(lo, 0.0);
  EXPECT_EQ(hi, 0.0);
}

namespace {
nlohmann::json record(int index, const std::string& label, bool perturbed, bool converged, double et, double er,
                      int iterations, double compute_s, int sw = -1) {
  return {{"index", index},
          {"label", label},
          {"perturbed", perturbed},
          {"converged", converged},
          {"et_cm", et},
          {"er_deg", er},
          {"iterations", iterations},
          {"compute_s", compute_s},
          {"switch_iteration", sw},
          {"peak_rss_mb", 100.0 + index}};
}
}  // namespace

TEST(Report, SummariseGroupsAndAveragesConvergedOnly) {
  std::vector<nlohmann::json> recs = {
      record(0, "orb", false, true, 1.0, 0.5, 100, 1.0),     record(1, "orb", false, true, 3.0, 1.5, 300, 1.0),
      record(2, "orb", false, false, 50.0, 40.0, 1500, 8.0), record(0, "orb", true, true, 2.0, 1.0, 200, 2.0, 50),
      record(0, "orb", false, true, 9.0, 9.0, 10, 1.0),  // a repeated trial from another shard: dropped
  };
  const auto rows = summarise(recs);
  ASSERT_EQ(rows.size(), 2u);
  const auto& r = rows[0];
  EXPECT_EQ(r.label, "orb");
  EXPECT_FALSE(r.perturbed);
  EXPECT_EQ(r.trials, 3);
  EXPECT_EQ(r.converged, 2);
  EXPECT_EQ(r.duplicates, 1);
  EXPECT_NEAR(r.rate, 200.0 / 3.0, 1e-9);
  EXPECT_NEAR(r.et_mean, 2.0, 1e-12);
  EXPECT_NEAR(r.et_std, 1.0, 1e-12);  // population std of {1, 3}
  EXPECT_NEAR(r.er_mean, 1.0, 1e-12);
  EXPECT_NEAR(r.effective_fps, 1900.0 / 10.0, 1e-9);
  EXPECT_NEAR(r.peak_rss_mb, 102.0, 1e-12);
  EXPECT_EQ(r.switched, 0);
  EXPECT_TRUE(rows[1].perturbed);
  EXPECT_EQ(rows[1].switched, 1);
  EXPECT_NEAR(rows[1].switch_mean, 50.0, 1e-12);
  const std::string md = reportMarkdown(rows);
  EXPECT_NE(md.find("| orb | no | 3 | 66.7"), std::string::npos) << md;
  EXPECT_NE(reportCsv(rows).find("orb,1,1,1,100"), std::string::npos);
}

// Errors keep the paper's two decimals, with more only where the mean would otherwise lose its first two significant
// digits (millimetre-level rows read "0.00 +- 0.00" with a fixed format).
TEST(Report, MarkdownErrorsShowTwoSignificantDigitsOfTheMean) {
  const auto rows = summarise(
      {record(0, "sift", false, true, 0.002, 0.002, 300, 1.0), record(1, "sift", false, true, 0.005, 0.005, 300, 1.0),
       record(0, "orb", false, true, 0.10, 0.10, 300, 1.0), record(1, "orb", false, true, 0.24, 0.24, 300, 1.0),
       record(0, "akaze", false, true, 0.059, 0.059, 300, 1.0), record(0, "vitvs", false, true, 12.5, 12.5, 300, 1.0),
       record(0, "dino", false, true, 0.0996, 0.0996, 300, 1.0)});
  const std::string md = reportMarkdown(rows);
  EXPECT_NE(md.find("| 0.0035 +- 0.0015 | 0.0035 +- 0.0015 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.17 +- 0.07 | 0.17 +- 0.07 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.059 +- 0.000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 12.50 +- 0.00 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 0.10 +- 0.00 |"), std::string::npos) << md;  // 0.0996 rounds into the next decade
}

// The same trial index on another poster or at another clock is another experiment: its own row, not a repeat.
TEST(Report, PostersAndClocksAreSeparateRows) {
  auto on = [](int index, const std::string& poster, const std::string& clock, bool converged) {
    nlohmann::json j = record(index, "orb", false, converged, 0.2, 0.1, 700, 10.0);
    j["poster"] = poster;
    j["clock"] = clock;
    return j;
  };
  const std::string hollywood = "../shared/benchmark/hollywood/poster.png";
  const std::string solvay =
      "/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png";
  const auto rows = summarise({on(0, hollywood, "fps:22.4", true), on(5, hollywood, "fps:22.4", true),
                               on(0, solvay, "fps:22.4", false), on(0, hollywood, "fixed", true),
                               on(5, hollywood, "fps:22.4", false)});  // the only true repeat
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].trials, 2);
  EXPECT_EQ(rows[0].duplicates, 1);
  EXPECT_EQ(rows[1].poster, solvay);
  EXPECT_EQ(rows[1].converged, 0);
  EXPECT_EQ(rows[2].clock, "fixed");
  const std::string md = reportMarkdown(rows);
  EXPECT_NE(md.find("| orb @ hollywood/poster.png [fps:22.4] | no | 2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| orb @ Solvay/Solvay_conference_1927_Version2_2126x1463.png [fps:22.4] | no | 1 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| orb @ hollywood/poster.png [fixed] | no | 1 |"), std::string::npos) << md;
  // One poster and one clock per label: the Method cell is the bare label.
  EXPECT_NE(reportMarkdown({rows[0]}).find("| orb | no | 2 |"), std::string::npos);
  EXPECT_NE(reportCsv(rows).find(",fixed,0,-1,"), std::string::npos);  // no camera-clock timing
}

TEST(Report, AlignmentIsJudgedAgainstTheIdealRotation) {
  auto aligning = [](int index, int rotation, int ideal) {
    nlohmann::json j = record(index, "artvs", false, true, 1.0, 1.0, 10, 1.0);
    j["method"] = "artvs";
    j["trials"] = 500;
    j["rotation_deg"] = rotation;
    if (ideal >= 0) j["ideal_rotation_deg"] = ideal;
    return j;
  };
  PoseSamplerParams params;
  params.count = 500;
  const int ideal7 = idealRotationDeg(sampleInitialPoses(params)[7].wMc, desiredCameraPose());
  // Recorded ideal angles (right, wrong) and one recomputed from the pose set (record 7 lacks the field).
  std::vector<nlohmann::json> recs = {aligning(0, 90, 90), aligning(1, 0, 180), aligning(7, ideal7, -1)};
  nlohmann::json orb = record(0, "orb", false, true, 1.0, 1.0, 10, 1.0);
  orb["method"] = "orb";
  orb["trials"] = 500;
  orb["rotation_deg"] = 0;
  recs.push_back(orb);
  const auto rows = summarise(recs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].alignment_judged, 3);
  EXPECT_EQ(rows[0].aligned, 2);
  EXPECT_EQ(rows[1].alignment_judged, 0);  // classical methods do not align
  const std::string md = reportMarkdown(rows);
  EXPECT_NE(md.find("| 2/3 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| - |\n"), std::string::npos) << md;
}

TEST(Report, MalformedLinesAreErrorsNamingFileAndLine) {
  const auto dir = std::filesystem::temp_directory_path() / "artvs_report_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / "bad.jsonl").string();
  {
    std::ofstream out(path);
    out << record(0, "x", false, true, 1, 1, 1, 1).dump() << "\n{not json\n";
  }
  try {
    readTrialRecords({path});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.jsonl:2"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(path);
    out << R"({"index": 0, "label": "x"})"
        << "\n";
  }
  EXPECT_THROW(readTrialRecords({path}), Error);
  EXPECT_THROW(readTrialRecords({(dir / "missing.jsonl").string()}), Error);
}

// Camera-clock rows (docs/camera-rate.md) get their timing in simulated seconds: time-to-goal over the converged
// trials only, latency over all, and the multi-rate loop's refresh figures; other clocks have no timing table.
TEST(Report, CameraClockRowsSummariseTimeToGoalAndRefreshes) {
  auto timed = [](int index, const std::string& label, bool converged, double goal, double latency) {
    nlohmann::json j = record(index, label, false, converged, converged ? 0.01 : 80.0, 0.01, 300, 3.0);
    j["clock"] = "camera:15";
    j["sim_time_s"] = 20.0;
    j["goal_time_s"] = converged ? goal : -1.0;
    j["latency_s"] = latency;
    return j;
  };
  std::vector<nlohmann::json> recs = {timed(0, "sync", true, 2.0, 0.7), timed(5, "sync", false, -1, 0.9),
                                      timed(0, "multirate", true, 2.0, 0), timed(5, "multirate", true, 3.0, 0)};
  for (int i : {2, 3}) {
    recs[static_cast<size_t>(i)]["loop"] = "multirate";
    recs[static_cast<size_t>(i)]["refresh_age_s"] = i == 2 ? 1.0 : 1.2;
    recs[static_cast<size_t>(i)]["refreshes"] = i == 2 ? 30 : 40;
    recs[static_cast<size_t>(i)]["tracked_points"] = 23.0;
  }
  recs.push_back(record(0, "orb", false, true, 0.5, 0.5, 100, 1.0));
  const auto rows = summarise(recs);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].timed, 2);
  EXPECT_DOUBLE_EQ(rows[0].goal_time_mean, 2.0);  // the diverged trial has no time-to-goal
  EXPECT_DOUBLE_EQ(rows[0].latency_mean, 0.8);
  EXPECT_EQ(rows[0].multirate, 0);
  EXPECT_DOUBLE_EQ(rows[1].goal_time_mean, 2.5);
  EXPECT_DOUBLE_EQ(rows[1].goal_time_std, 0.5);
  EXPECT_DOUBLE_EQ(rows[1].refresh_age_mean, 1.1);
  EXPECT_DOUBLE_EQ(rows[1].refreshes_mean, 35.0);
  EXPECT_DOUBLE_EQ(rows[1].tracked_points_mean, 23.0);
  EXPECT_EQ(rows[2].timed, 0);
  EXPECT_EQ(rows[2].goal_time_mean, -1.0);
  const std::string md = reportMarkdown(rows);
  EXPECT_NE(md.find("Camera clock timing"), std::string::npos) << md;
  EXPECT_NE(md.find("| sync | no | 2 | 1 | 2.00 +- 0.00 | 0.800 | - | - | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| multirate | no | 2 | 2 | 2.50 +- 0.50 | 0.000 | 1.100 | 35.0 | 23.0 |"), std::string::npos)
      << md;
  EXPECT_EQ(md.find("| orb | no | 1 | 1 |"), std::string::npos) << md;  // not in the timing table
  EXPECT_TRUE(timingMarkdown({rows[2]}).empty());
  EXPECT_EQ(reportJson(rows)[1]["goal_time_mean"], 2.5);
}

// Tabletop trials: the grasp table counts grasps with their interval and the failures by reason.
TEST(Report, TabletopRowsSummariseGraspsAndTheirFailures) {
  std::vector<nlohmann::json> recs;
  const char* reasons[] = {"ok", "ok", "ok", "not_converged", "yaw"};
  for (int i = 0; i < 5; ++i) {
    nlohmann::json j = record(i, "artvs-bottle-wood", false, i < 4, 0.5, 0.5, 100, 1.0);
    j["grasp_success"] = i < 3;
    j["grasp_reason"] = reasons[i];
    recs.push_back(j);
  }
  recs.push_back(record(0, "orb", false, true, 0.5, 0.5, 100, 1.0));  // a poster row: no grasp table row
  const auto rows = summarise(recs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].grasp_trials, 5);
  EXPECT_EQ(rows[0].grasped, 3);
  EXPECT_EQ(rows[0].grasp_failures.at("yaw"), 1);
  EXPECT_EQ(rows[1].grasp_trials, 0);
  const std::string md = reportMarkdown(rows);
  EXPECT_NE(md.find("Grasps:"), std::string::npos) << md;
  EXPECT_NE(md.find("| artvs-bottle-wood | 5 | 4 | 3 = 60.0 ("), std::string::npos) << md;
  EXPECT_NE(md.find("| not_converged 1, yaw 1 |"), std::string::npos) << md;
  EXPECT_TRUE(graspMarkdown({rows[1]}).empty());
}
