#pragma once
// Table I from trial JSONL files: convergence rate with a 95% Wilson interval, final position and orientation
// errors (mean +- std over converged trials), iterations, phase switch, effective FPS and peak memory.
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace artvs {

// Wilson score interval for k successes out of n at z = 1.96; {0, 0} for n = 0.
std::pair<double, double> wilsonInterval(int k, int n, double z = 1.959963984540054);

struct ReportRow {
  std::string label;
  bool perturbed = false;
  std::string poster;  // as recorded; empty for records older than the field
  std::string clock;   // "fixed", "wall" or "fps:F"
  int trials = 0, converged = 0;
  double rate = 0, rate_lo = 0, rate_hi = 0;                // percent
  double et_mean = 0, et_std = 0, er_mean = 0, er_std = 0;  // over converged trials
  double iterations_mean = 0;
  double switch_mean = -1;  // mean first tiled iteration over trials that switched
  int switched = 0;
  double effective_fps = 0;  // total iterations / total compute seconds
  double peak_rss_mb = 0;
  int duplicates = 0;  // repeated trial indices dropped while merging
  // Rotation alignment against its ground truth (idealRotationDeg), over the trials of methods that align.
  int aligned = 0, alignment_judged = 0;
  // The camera clock's timing (docs/camera-rate.md), over the trials that carry it (timed; 0: another clock).
  int timed = 0;
  double goal_time_mean = -1, goal_time_std = 0;  // simulated seconds, over the converged timed trials
  double latency_mean = -1;                       // frame age behind each command (the synchronous loop)
  int multirate = 0;                              // trials of the multi-rate loop, which add:
  double refresh_age_mean = -1, refreshes_mean = -1, tracked_points_mean = -1;
  // Tabletop grasp trials (docs/grasping.md): trials with a grasp judgement, of them grasped, and the others by reason.
  int grasp_trials = 0, grasped = 0;
  double grasp_lo = 0, grasp_hi = 0;  // percent, Wilson 95 %
  std::map<std::string, int> grasp_failures;
};

// Reads JSONL files (shards of one or several runs); a malformed line is an Error naming file and line.
std::vector<nlohmann::json> readTrialRecords(const std::vector<std::string>& paths);

// Groups by (label, perturbed, poster, clock), keeping the first record of each trial index, in first-seen order:
// the same trial index on another poster or clock is another experiment, not a repeat.
std::vector<ReportRow> summarise(const std::vector<nlohmann::json>& records);

// Table I's column headers and one row's cells, as every format shows them (Markdown, HTML). The Method cell names
// the label, plus the poster and/or clock where rows of that label differ in them.
const std::vector<std::string>& reportColumns();
std::vector<std::string> reportCells(const ReportRow& row, const std::vector<ReportRow>& rows);

// The camera clock's timing table (time-to-goal, latency, refreshes), for the rows that carry timing; empty when
// none does. reportMarkdown appends it below Table I.
std::string timingMarkdown(const std::vector<ReportRow>& rows);
// The grasping table (grasp success with its interval and the failures by reason) for the rows of tabletop trials;
// empty when none has any. reportMarkdown appends it too.
std::string graspMarkdown(const std::vector<ReportRow>& rows);
std::string reportMarkdown(const std::vector<ReportRow>& rows);
std::string reportCsv(const std::vector<ReportRow>& rows);
nlohmann::json reportJson(const std::vector<ReportRow>& rows);

}  // namespace artvs
