#include "artvs/benchmark/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "artvs/core/error.h"
#include "artvs/servoing/method_factory.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/trial.h"

namespace artvs {

std::pair<double, double> wilsonInterval(int k, int n, double z) {
  if (n <= 0) return {0.0, 0.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  // The interval always contains p; clamping to p keeps rounding from putting 1.0 just outside it at k = n
  // (centre + half = 0.99999999999999989 at 35 of 35), which plotted as a negative error bar.
  return {std::clamp(centre - half, 0.0, p), std::clamp(centre + half, p, 1.0)};
}

std::vector<nlohmann::json> readTrialRecords(const std::vector<std::string>& paths) {
  std::vector<nlohmann::json> out;
  for (const auto& path : paths) {
    std::ifstream in(path);
    if (!in) throw Error("cannot read " + path);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(line);
      } catch (const nlohmann::json::exception& e) {
        throw Error(path + ":" + std::to_string(n) + ": not a JSON object (" + e.what() + ")");
      }
      for (const char* key : {"index", "label", "perturbed", "converged", "iterations", "et_cm", "er_deg", "compute_s"})
        if (!j.contains(key)) throw Error(path + ":" + std::to_string(n) + ": missing field '" + key + "'");
      out.push_back(std::move(j));
    }
  }
  return out;
}

namespace {

void meanStd(const std::vector<double>& v, double& mean, double& sd) {
  mean = sd = 0;
  if (v.empty()) return;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  for (double x : v) sd += (x - mean) * (x - mean);
  // Population standard deviation, as NumPy's default (ddof = 0) that the reference tables use.
  sd = std::sqrt(sd / static_cast<double>(v.size()));
}

}  // namespace

namespace {

// The right alignment angle of a record: its own field, or (records written before the field existed) recomputed
// from its pose set; -1 for methods that do not align.
int idealRotationOf(const nlohmann::json& j) {
  if (j.contains("ideal_rotation_deg")) return j["ideal_rotation_deg"].get<int>();
  const std::string method = j.value("method", "");
  const int n = j.value("trials", 0), index = j.value("index", -1);
  if ((!isVitMethod(method) && method != "oracle") || n <= 0 || n % 4 || index < 0 || index >= n) return -1;
  static std::map<int, std::vector<InitialPose>> pose_sets;
  auto& poses = pose_sets[n];
  if (poses.empty()) {
    PoseSamplerParams params;
    params.count = n;
    poses = sampleInitialPoses(params);
  }
  return idealRotationDeg(poses[static_cast<size_t>(index)].wMc, desiredCameraPose());
}

}  // namespace

std::vector<ReportRow> summarise(const std::vector<nlohmann::json>& records) {
  using Key = std::tuple<std::string, bool, std::string, std::string>;  // label, perturbed, poster, clock
  std::vector<Key> order;
  std::map<Key, std::vector<const nlohmann::json*>> groups;
  std::map<Key, int> duplicates;
  std::map<Key, std::set<int>> seen;
  for (const auto& j : records) {
    const Key key{j["label"].get<std::string>(), j["perturbed"].get<bool>(), j.value("poster", ""),
                  j.value("clock", "")};
    if (!groups.count(key)) order.push_back(key);
    if (!seen[key].insert(j["index"].get<int>()).second) {
      ++duplicates[key];
      continue;
    }
    groups[key].push_back(&j);
  }
  std::vector<ReportRow> rows;
  for (const auto& key : order) {
    ReportRow r;
    std::tie(r.label, r.perturbed, r.poster, r.clock) = key;
    r.duplicates = duplicates[key];
    std::vector<double> et, er, goal;
    double iters = 0, compute = 0, switch_sum = 0, latency = 0, refresh_age = 0, refreshes = 0, tracked = 0;
    for (const auto* j : groups[key]) {
      ++r.trials;
      iters += (*j)["iterations"].get<double>();
      compute += (*j)["compute_s"].get<double>();
      if ((*j)["converged"].get<bool>()) {
        ++r.converged;
        et.push_back((*j)["et_cm"].get<double>());
        er.push_back((*j)["er_deg"].get<double>());
      }
      if (j->contains("grasp_success")) {  // a tabletop trial's grasp
        ++r.grasp_trials;
        if ((*j)["grasp_success"].get<bool>()) ++r.grasped;
        else ++r.grasp_failures[j->value("grasp_reason", "?")];
      }
      if (j->contains("sim_time_s")) {  // the camera clock
        ++r.timed;
        latency += j->value("latency_s", 0.0);
        if ((*j)["converged"].get<bool>() && j->value("goal_time_s", -1.0) >= 0)
          goal.push_back((*j)["goal_time_s"].get<double>());
        if (j->value("loop", "") == "multirate") {
          ++r.multirate;
          refresh_age += j->value("refresh_age_s", 0.0);
          refreshes += j->value("refreshes", 0.0);
          tracked += j->value("tracked_points", 0.0);
        }
      }
      const int sw = j->value("switch_iteration", -1);
      if (sw >= 0) {
        ++r.switched;
        switch_sum += sw;
      }
      r.peak_rss_mb = std::max(r.peak_rss_mb, j->value("peak_rss_mb", 0.0));
      if (j->contains("residual_roll_deg") && j->contains("align_spacing_deg")) {
        ++r.alignment_judged;
        r.aligned += alignmentRight((*j)["residual_roll_deg"].get<double>(), (*j)["align_spacing_deg"].get<double>());
      } else if (const int ideal = idealRotationOf(*j); ideal >= 0) {  // records from before residual_roll_deg
        ++r.alignment_judged;
        r.aligned += j->value("rotation_deg", -1.0) == ideal ? 1 : 0;
      }
    }
    const auto [lo, hi] = wilsonInterval(r.converged, r.trials);
    r.rate = r.trials ? 100.0 * r.converged / r.trials : 0;
    r.rate_lo = 100 * lo;
    r.rate_hi = 100 * hi;
    meanStd(et, r.et_mean, r.et_std);
    meanStd(er, r.er_mean, r.er_std);
    r.iterations_mean = r.trials ? iters / r.trials : 0;
    r.switch_mean = r.switched ? switch_sum / r.switched : -1;
    r.effective_fps = compute > 0 ? iters / compute : 0;
    if (!goal.empty()) meanStd(goal, r.goal_time_mean, r.goal_time_std);
    const auto [glo, ghi] = wilsonInterval(r.grasped, r.grasp_trials);
    r.grasp_lo = 100 * glo;
    r.grasp_hi = 100 * ghi;
    if (r.timed) r.latency_mean = latency / r.timed;
    if (r.multirate) {
      r.refresh_age_mean = refresh_age / r.multirate;
      r.refreshes_mean = refreshes / r.multirate;
      r.tracked_points_mean = tracked / r.multirate;
    }
    rows.push_back(r);
  }
  return rows;
}

namespace {

// "hollywood/poster.png" for ".../benchmark/hollywood/poster.png": enough of the path to tell posters apart.
std::string shortPosterName(const std::string& path) {
  if (path.empty()) return "poster?";
  const std::filesystem::path p(path);
  const std::string parent = p.parent_path().filename().string();
  return parent.empty() ? p.filename().string() : parent + "/" + p.filename().string();
}

std::string methodCell(const ReportRow& row, const std::vector<ReportRow>& rows) {
  bool poster_differs = false, clock_differs = false;
  for (const auto& other : rows) {
    if (other.label != row.label) continue;
    poster_differs = poster_differs || other.poster != row.poster;
    clock_differs = clock_differs || other.clock != row.clock;
  }
  std::string cell = row.label;
  if (poster_differs) cell += " @ " + shortPosterName(row.poster);
  if (clock_differs) cell += " [" + (row.clock.empty() ? std::string("clock?") : row.clock) + "]";
  return cell;
}

// "mean +- std" with the paper's two decimals, or as many more (up to four) as show the mean's first two significant
// digits: millimetre-level classical rows would otherwise all read "0.00 +- 0.00".
std::string meanStdCell(double mean, double std_dev) {
  int decimals = 2;
  if (std::isfinite(mean) && std::abs(mean) > 0.0)
    decimals = std::clamp(1 - static_cast<int>(std::floor(std::log10(std::abs(mean)))), 2, 4);
  // 0.0996 rounds up into the next decade: 0.10, not 0.100.
  if (decimals > 2 && std::round(std::abs(mean) * std::pow(10.0, decimals)) >= 100.0) --decimals;
  char b[96];
  std::snprintf(b, sizeof b, "%.*f +- %.*f", decimals, mean, decimals, std_dev);
  return b;
}

}  // namespace

const std::vector<std::string>& reportColumns() {
  static const std::vector<std::string> columns = {
      "Method",     "Perturbed",  "Trials", "Converged [%] (95% CI)", "Position [cm]", "Orientation [deg]",
      "Iterations", "Switch it.", "FPS",    "Peak RSS [MB]",          "Aligned"};
  return columns;
}

std::vector<std::string> reportCells(const ReportRow& r, const std::vector<ReportRow>& rows) {
  auto format = [](const char* fmt, auto... args) {
    char b[128];
    std::snprintf(b, sizeof b, fmt, args...);
    return std::string(b);
  };
  const std::string sw = r.switched ? format("%.0f (%d)", r.switch_mean, r.switched) : "-";
  const std::string aligned =
      r.alignment_judged ? std::to_string(r.aligned) + "/" + std::to_string(r.alignment_judged) : "-";
  return {methodCell(r, rows),
          r.perturbed ? "yes" : "no",
          std::to_string(r.trials),
          format("%.1f (%.1f-%.1f)", r.rate, r.rate_lo, r.rate_hi),
          meanStdCell(r.et_mean, r.et_std),
          meanStdCell(r.er_mean, r.er_std),
          format("%.0f", r.iterations_mean),
          sw,
          format("%.1f", r.effective_fps),
          format("%.0f", r.peak_rss_mb),
          aligned};
}

std::string timingMarkdown(const std::vector<ReportRow>& rows) {
  std::ostringstream s;
  auto number = [](double v, const char* fmt) {
    if (v < 0) return std::string("-");
    char b[64];
    std::snprintf(b, sizeof b, fmt, v);
    return std::string(b);
  };
  bool any = false;
  for (const auto& r : rows) {
    if (!r.timed) continue;
    if (!any) {
      s << "| Method | Perturbed | Trials | Converged | Time-to-goal [s] | Latency [s] | Refresh age [s] | Refreshes "
           "| Tracked points |\n|---|---|---|---|---|---|---|---|---|\n";
      any = true;
    }
    char goal[96] = "-";
    if (r.goal_time_mean >= 0) std::snprintf(goal, sizeof goal, "%.2f +- %.2f", r.goal_time_mean, r.goal_time_std);
    s << "| " << methodCell(r, rows) << " | " << (r.perturbed ? "yes" : "no") << " | " << r.timed << " | "
      << r.converged << " | " << goal << " | " << number(r.latency_mean, "%.3f") << " | "
      << number(r.refresh_age_mean, "%.3f") << " | " << number(r.refreshes_mean, "%.1f") << " | "
      << number(r.tracked_points_mean, "%.1f") << " |\n";
  }
  return s.str();
}

std::string graspMarkdown(const std::vector<ReportRow>& rows) {
  std::ostringstream s;
  bool any = false;
  for (const auto& r : rows) {
    if (!r.grasp_trials) continue;
    if (!any) {
      s << "| Method | Trials | Converged | Grasped [%] (95% CI) | Failures |\n|---|---|---|---|---|\n";
      any = true;
    }
    std::string failures;
    for (const auto& [reason, n] : r.grasp_failures)
      failures += (failures.empty() ? "" : ", ") + reason + " " + std::to_string(n);
    char rate[96];
    std::snprintf(rate, sizeof rate, "%d = %.1f (%.1f-%.1f)", r.grasped, 100.0 * r.grasped / r.grasp_trials, r.grasp_lo,
                  r.grasp_hi);
    s << "| " << methodCell(r, rows) << " | " << r.grasp_trials << " | " << r.converged << " | " << rate << " | "
      << (failures.empty() ? "-" : failures) << " |\n";
  }
  return s.str();
}

std::string reportMarkdown(const std::vector<ReportRow>& rows) {
  std::ostringstream s;
  auto line = [&s](const std::vector<std::string>& cells) {
    for (const auto& c : cells) s << "| " << c << ' ';
    s << "|\n";
  };
  line(reportColumns());
  for (size_t i = 0; i < reportColumns().size(); ++i) s << "|---";
  s << "|\n";
  for (const auto& r : rows) line(reportCells(r, rows));
  // The camera clock's rows: time as a robot sees it (simulated seconds), below the table.
  if (const std::string timing = timingMarkdown(rows); !timing.empty()) s << "\nCamera clock timing:\n\n" << timing;
  if (const std::string grasps = graspMarkdown(rows); !grasps.empty()) s << "\nGrasps:\n\n" << grasps;
  return s.str();
}

std::string reportCsv(const std::vector<ReportRow>& rows) {
  std::ostringstream s;
  s << "label,perturbed,trials,converged,rate,rate_lo,rate_hi,et_mean,et_std,er_mean,er_std,iterations_mean,"
       "switch_mean,switched,effective_fps,peak_rss_mb,aligned,alignment_judged,poster,clock,timed,goal_time_mean,"
       "goal_time_std,latency_mean,refresh_age_mean,refreshes_mean,tracked_points_mean\n";
  for (const auto& r : rows)
    s << r.label << ',' << (r.perturbed ? 1 : 0) << ',' << r.trials << ',' << r.converged << ',' << r.rate << ','
      << r.rate_lo << ',' << r.rate_hi << ',' << r.et_mean << ',' << r.et_std << ',' << r.er_mean << ',' << r.er_std
      << ',' << r.iterations_mean << ',' << r.switch_mean << ',' << r.switched << ',' << r.effective_fps << ','
      << r.peak_rss_mb << ',' << r.aligned << ',' << r.alignment_judged << ',' << r.poster << ',' << r.clock << ','
      << r.timed << ',' << r.goal_time_mean << ',' << r.goal_time_std << ',' << r.latency_mean << ','
      << r.refresh_age_mean << ',' << r.refreshes_mean << ',' << r.tracked_points_mean << '\n';
  return s.str();
}

nlohmann::json reportJson(const std::vector<ReportRow>& rows) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : rows)
    a.push_back({{"label", r.label},
                 {"perturbed", r.perturbed},
                 {"trials", r.trials},
                 {"converged", r.converged},
                 {"rate", r.rate},
                 {"rate_lo", r.rate_lo},
                 {"rate_hi", r.rate_hi},
                 {"et_mean", r.et_mean},
                 {"et_std", r.et_std},
                 {"er_mean", r.er_mean},
                 {"er_std", r.er_std},
                 {"iterations_mean", r.iterations_mean},
                 {"switch_mean", r.switch_mean},
                 {"switched", r.switched},
                 {"effective_fps", r.effective_fps},
                 {"peak_rss_mb", r.peak_rss_mb},
                 {"duplicates", r.duplicates},
                 {"aligned", r.aligned},
                 {"alignment_judged", r.alignment_judged},
                 {"poster", r.poster},
                 {"clock", r.clock},
                 {"timed", r.timed},
                 {"goal_time_mean", r.goal_time_mean},
                 {"goal_time_std", r.goal_time_std},
                 {"latency_mean", r.latency_mean},
                 {"refresh_age_mean", r.refresh_age_mean},
                 {"refreshes_mean", r.refreshes_mean},
                 {"tracked_points_mean", r.tracked_points_mean},
                 {"grasp_trials", r.grasp_trials},
                 {"grasped", r.grasped},
                 {"grasp_failures", r.grasp_failures}});
  return a;
}

}  // namespace artvs
