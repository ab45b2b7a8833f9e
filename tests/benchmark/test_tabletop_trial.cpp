// Tabletop grasp trials through the run layer (issue 42): the settings, the record's fields, and a trial that replays
// to the same record.
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/error.h"

using namespace artvs;

TEST(TabletopTrial, SettingsReachTheSceneAndBadOnesAreRefused) {
  const SimRunConfig c = simRunConfigFrom({{"method", "orb"},
                                           {"scene", "tabletop"},
                                           {"tabletop_category", "box"},
                                           {"tabletop_background", "towel"},
                                           {"tabletop_instance", "2"},
                                           {"tabletop_distractors", "3"}});
  EXPECT_EQ(c.scene, "tabletop");
  EXPECT_EQ(c.tabletop.category, ObjectCategory::Box);
  EXPECT_EQ(c.tabletop.background, TableBackground::Towel);
  EXPECT_EQ(c.test_instance, 2);
  EXPECT_EQ(c.tabletop.distractors, 3);
  EXPECT_THROW(simRunConfigFrom({{"scene", "tabletop"}, {"tabletop_instance", "6"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"scene", "tabletop"}, {"tabletop_background", "marble"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"scene", "tabletop"}, {"tabletop_category", "shoe"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"scene", "tabletop"}, {"perturb", "true"}}), Error);
  EXPECT_THROW(simRunConfigFrom({{"scene", "kitchen"}}), Error);
}

TEST(TabletopTrial, ATrialReplaysToItsRecordWithItsGrasp) {
  const SimRunConfig c = simRunConfigFrom({{"method", "orb"},
                                           {"scene", "tabletop"},
                                           {"tabletop_background", "kraft"},
                                           {"clutter_moved", "true"},
                                           {"max_iterations", "25"}});
  const SimTrials trials(c);
  const nlohmann::json a = trials.record(trials.run(40)), b = trials.record(trials.run(40));
  for (const auto& [key, value] : a.items()) {
    if (key.ends_with("_s") || key == "peak_rss_mb") continue;  // the machine's times
    ASSERT_TRUE(b.contains(key)) << key;
    EXPECT_EQ(b[key], value) << key;
  }
  EXPECT_EQ(a["scene"], "tabletop");
  EXPECT_EQ(a["tabletop_category"], "bottle");
  EXPECT_EQ(a["tabletop_background"], "kraft");
  EXPECT_EQ(a["tabletop_instance"], 0);
  EXPECT_EQ(a["clutter_moved"], true);
  // A grasp is tried once the run settles by its own stop rules; otherwise the reason names how it ended.
  const std::set<std::string> judged = {"ok",       "no_depth",        "yaw",      "off_grasp_extent", "jaw_on_object",
                                        "too_high", "table_collision", "collision"};
  ASSERT_TRUE(a.contains("grasp_reason"));
  const std::string reason = a["grasp_reason"], stop = a["stop_reason"];
  const bool settled = stop == "converged_pose" || stop == "converged_pixels" || stop == "velocity_settled";
  if (settled) {
    EXPECT_TRUE(judged.count(reason)) << reason;
  } else {
    EXPECT_EQ(reason, "servo_" + stop);
  }
  EXPECT_EQ(a["grasp_success"], reason == "ok");
}
