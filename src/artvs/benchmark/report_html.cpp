#include "artvs/benchmark/report_html.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "artvs/core/error.h"

namespace artvs {

namespace fs = std::filesystem;

namespace {

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// A whole cell as a number ("inf" and "nan" included: a diverged trial may write them); nullopt otherwise.
std::optional<double> parseNumber(const std::string& cell) {
  if (cell.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size()) return std::nullopt;
  return v;
}

std::string num(double v, int decimals = 1) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// Percent-encodes what a relative URL path may not hold as it is (spaces, '#', '?', '%', non-ASCII bytes).
std::string urlPath(const std::string& path) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (const unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_' || c == '~') out += static_cast<char>(c);
    else out += {'%', hex[c >> 4], hex[c & 15]};
  }
  return out;
}

// `target` relative to the folder `base` (both as given or absolute), '/'-separated.
std::string relativeTo(const std::string& target, const fs::path& base) {
  const fs::path rel = fs::weakly_canonical(fs::absolute(target)).lexically_relative(fs::weakly_canonical(base));
  return (rel.empty() ? fs::path(target) : rel).generic_string();
}

constexpr const char* kBarColour = "#e6550d";  // the summary figure's bars (the Chromium test looks for it)
constexpr const char* kCurveColours[3] = {"#1f77b4", "#2ca02c", "#7b3294"};  // et, er, mean px: none near the bars

constexpr const char* kStyle = R"(
body { font: 14px/1.4 sans-serif; margin: 24px; color: #222; background: #fff; }
h1 { font-size: 22px; } h2 { font-size: 17px; margin-top: 28px; }
table { border-collapse: collapse; }
th, td { border: 1px solid #ccc; padding: 4px 8px; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.traces { display: flex; flex-wrap: wrap; gap: 12px; }
.trace { border: 1px solid #ddd; padding: 4px; }
.trace p { margin: 0 0 2px 0; }
svg text { font: 11px sans-serif; fill: #333; }
.note { color: #666; }
)";

// Horizontal bars: each row's convergence rate, its 95% Wilson interval as a whisker.
std::string convergenceFigure(const std::vector<ReportRow>& rows) {
  std::vector<std::string> labels;
  size_t longest = 0;
  for (const auto& r : rows) {
    labels.push_back(reportCells(r, rows)[0] + (r.perturbed ? " (perturbed)" : ""));
    longest = std::max(longest, labels.back().size());
  }
  const int label_w = std::clamp(static_cast<int>(longest) * 7 + 16, 120, 420), plot_w = 420, row_h = 28, top = 24;
  const int width = label_w + plot_w + 70, height = top + row_h * static_cast<int>(rows.size()) + 30;
  auto x = [&](double percent) { return label_w + plot_w * std::clamp(percent, 0.0, 100.0) / 100.0; };
  std::ostringstream s;
  s << "<svg id=\"convergence\" width=\"" << width << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << ' '
    << height << "\" role=\"img\" aria-label=\"Converged [%] per row with its 95% interval\">\n";
  for (int p = 0; p <= 100; p += 25) {
    s << "<line x1=\"" << num(x(p)) << "\" y1=\"" << top - 6 << "\" x2=\"" << num(x(p)) << "\" y2=\"" << height - 24
      << "\" stroke=\"#ddd\"/>";
    s << "<text x=\"" << num(x(p)) << "\" y=\"" << height - 10 << "\" text-anchor=\"middle\">" << p << "</text>\n";
  }
  s << "<text x=\"" << label_w << "\" y=\"12\">converged [%], whiskers: 95% interval</text>\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    const ReportRow& r = rows[i];
    const double y = top + row_h * static_cast<double>(i), mid = y + row_h / 2.0 - 2;
    s << "<text x=\"" << label_w - 8 << "\" y=\"" << num(mid + 4) << "\" text-anchor=\"end\">" << htmlEscape(labels[i])
      << "</text>";
    s << "<rect class=\"bar\" x=\"" << label_w << "\" y=\"" << num(y + 3) << "\" width=\"" << num(x(r.rate) - label_w)
      << "\" height=\"" << row_h - 10 << "\" fill=\"" << kBarColour << "\"/>";
    s << "<path d=\"M" << num(x(r.rate_lo)) << ' ' << num(mid) << "H" << num(x(r.rate_hi)) << "M" << num(x(r.rate_lo))
      << ' ' << num(mid - 5) << "v10M" << num(x(r.rate_hi)) << ' ' << num(mid - 5)
      << "v10\" stroke=\"#222\" stroke-width=\"1.5\" fill=\"none\"/>";
    s << "<text x=\"" << num(x(100) + 6) << "\" y=\"" << num(mid + 4) << "\">" << num(r.rate) << "</text>\n";
  }
  s << "</svg>\n";
  return s.str();
}

// One trial's errors per iteration on a log scale, the first tiled iteration marked.
std::string traceFigure(const TrialTrace& t) {
  const int width = 380, height = 210, left = 44, right = 8, top = 8, bottom = 24;
  const int plot_w = width - left - right, plot_h = height - top - bottom;
  const std::vector<double>* series[3] = {&t.et_cm, &t.er_deg, &t.mean_px};
  double lo = INFINITY, hi = -INFINITY;
  for (const auto* v : series)
    for (const double e : *v)
      if (e > 0 && std::isfinite(e)) lo = std::min(lo, e), hi = std::max(hi, e);
  if (!std::isfinite(lo)) lo = 0.1, hi = 10;
  const int d0 = static_cast<int>(std::floor(std::log10(lo)));
  const int d1 = std::max(d0 + 1, static_cast<int>(std::ceil(std::log10(hi))));
  const int n = std::max(2, t.iteration.empty() ? 2 : t.iteration.back() + 1);
  auto x = [&](double it) { return left + plot_w * it / (n - 1); };
  auto y = [&](double v) { return top + plot_h - plot_h * (std::log10(v) - d0) / (d1 - d0); };
  std::ostringstream s;
  s << "<svg class=\"trace-plot\" width=\"" << width << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << ' '
    << height << "\" role=\"img\" aria-label=\"errors per iteration\">\n";
  for (int d = d0; d <= d1; ++d)
    s << "<line x1=\"" << left << "\" y1=\"" << num(y(std::pow(10.0, d))) << "\" x2=\"" << left + plot_w << "\" y2=\""
      << num(y(std::pow(10.0, d))) << "\" stroke=\"#e4e4e4\"/><text x=\"" << left - 4 << "\" y=\""
      << num(y(std::pow(10.0, d)) + 4) << "\" text-anchor=\"end\">1e" << d << "</text>\n";
  s << "<rect x=\"" << left << "\" y=\"" << top << "\" width=\"" << plot_w << "\" height=\"" << plot_h
    << "\" fill=\"none\" stroke=\"#999\"/>";
  s << "<text x=\"" << left << "\" y=\"" << height - 6 << "\">0</text><text x=\"" << left + plot_w << "\" y=\""
    << height - 6 << "\" text-anchor=\"end\">" << n - 1 << " iterations</text>\n";
  const auto sw = std::find(t.phase.begin(), t.phase.end(), 1);
  if (sw != t.phase.end()) {
    const double xs = x(t.iteration[static_cast<size_t>(sw - t.phase.begin())]);
    s << "<line x1=\"" << num(xs) << "\" y1=\"" << top << "\" x2=\"" << num(xs) << "\" y2=\"" << top + plot_h
      << "\" stroke=\"#888\" stroke-dasharray=\"4 3\"/><text x=\"" << num(xs + 3) << "\" y=\"" << top + 11
      << "\">tiled</text>\n";
  }
  // At most about 400 points a curve: a 1500-iteration trial stays a few kilobytes.
  const size_t step = std::max<size_t>(1, t.iteration.size() / 400);
  for (int k = 0; k < 3; ++k) {
    std::ostringstream points;
    auto flush = [&] {
      if (points.tellp() > 0)
        s << "<polyline points=\"" << points.str() << "\" fill=\"none\" stroke=\"" << kCurveColours[k]
          << "\" stroke-width=\"1.5\"/>\n";
      points.str("");
    };
    for (size_t i = 0; i < t.iteration.size(); i += step) {
      const size_t j = std::min(i, t.iteration.size() - 1);
      const double v = (*series[k])[j];
      if (!(v > 0) || !std::isfinite(v)) {  // no matches (mean px 0) or a diverged value: a gap
        flush();
        continue;
      }
      points << (points.tellp() > 0 ? " " : "") << num(x(t.iteration[j])) << ',' << num(y(v));
    }
    flush();
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace

std::string htmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

TrialTrace readTraceCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read trace " + path);
  TrialTrace t;
  t.path = path;
  const std::string stem = fs::path(path).stem().string();
  if (stem.rfind("trial_", 0) == 0) {
    const auto index = parseNumber(stem.substr(6));
    if (index && *index >= 0 && *index == std::floor(*index)) t.index = static_cast<int>(*index);
  }
  std::string line;
  if (!std::getline(in, line)) throw Error("trace " + path + ": empty (no header)");
  const std::vector<std::string> header = splitCsv(line);
  std::map<std::string, size_t> column;
  for (size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
  for (const char* name : {"iteration", "et_cm", "er_deg", "phase", "mean_px"})
    if (!column.count(name))
      throw Error("trace " + path + ": no column '" + name + "' (not a trace of artvs sim --trace)");
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::vector<std::string> cells = splitCsv(line);
    if (cells.size() != header.size())
      throw Error("trace " + path + ":" + std::to_string(n) + ": " + std::to_string(cells.size()) +
                  " cells, the header has " + std::to_string(header.size()));
    auto cell = [&](const char* name) {
      const auto v = parseNumber(cells[column[name]]);
      if (!v)
        throw Error("trace " + path + ":" + std::to_string(n) + ": " + name + " '" + cells[column[name]] +
                    "' is not a number");
      return *v;
    };
    t.iteration.push_back(static_cast<int>(cell("iteration")));
    t.et_cm.push_back(cell("et_cm"));
    t.er_deg.push_back(cell("er_deg"));
    t.phase.push_back(static_cast<int>(cell("phase")));
    t.mean_px.push_back(cell("mean_px"));
  }
  return t;
}

std::vector<TrialTrace> readTraceDir(const std::string& dir) {
  if (!fs::is_directory(dir)) throw Error("--traces: no folder " + dir);
  std::vector<TrialTrace> traces;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind("trial_", 0) == 0 && it->path().extension() == ".csv") traces.push_back(readTraceCsv(it->path()));
  }
  if (ec) throw Error("--traces: cannot list " + dir + " (" + ec.message() + ")");
  if (traces.empty()) throw Error("--traces: no trial_<index>.csv in " + dir + " (artvs sim --trace writes them)");
  std::sort(traces.begin(), traces.end(), [](const TrialTrace& a, const TrialTrace& b) {
    return a.index != b.index ? a.index < b.index : a.path < b.path;
  });
  return traces;
}

std::string reportHtml(const HtmlReport& report) {
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    // An empty icon: the browser asks for no favicon.ico either.
    << "<link rel=\"icon\" href=\"data:,\">\n<title>" << htmlEscape(report.title) << "</title>\n<style>" << kStyle
    << "</style>\n</head>\n<body>\n<h1>" << htmlEscape(report.title) << "</h1>\n";

  s << "<h2>Table I</h2>\n<table id=\"table-i\">\n<thead><tr>";
  for (const auto& c : reportColumns()) s << "<th>" << htmlEscape(c) << "</th>";
  s << "</tr></thead>\n<tbody>\n";
  for (const auto& r : report.rows) {
    s << "<tr>";
    const std::vector<std::string> cells = reportCells(r, report.rows);
    for (size_t i = 0; i < cells.size(); ++i)
      s << (i >= 2 ? "<td class=\"num\">" : "<td>") << htmlEscape(cells[i]) << "</td>";
    s << "</tr>\n";
  }
  s << "</tbody>\n</table>\n";
  s << "<p class=\"note\">Converged: Wilson 95% interval; position and orientation: mean +- std over the converged "
       "trials; FPS: iterations per second of compute.</p>\n";

  s << "<h2>Convergence</h2>\n";
  if (report.rows.empty()) s << "<p>No records.</p>\n";
  else s << convergenceFigure(report.rows);

  if (!report.traces.empty()) {
    s << "<h2>Per-trial traces</h2>\n<p class=\"note\">Log scale: <span style=\"color:" << kCurveColours[0]
      << "\">translation error [cm]</span>, <span style=\"color:" << kCurveColours[1]
      << "\">rotation error [deg]</span>, <span style=\"color:" << kCurveColours[2]
      << "\">mean pixel error of the matches [px]</span>; dashed: the first tiled iteration.</p>\n<div "
         "class=\"traces\">\n";
    for (size_t i = 0; i < report.traces.size(); ++i) {
      const TrialTrace& t = report.traces[i];
      const std::string name = fs::path(t.path).filename().string();
      const std::string href = i < report.trace_hrefs.size() ? report.trace_hrefs[i] : name;
      s << "<div class=\"trace\"><p>" << (t.index >= 0 ? "trial " + std::to_string(t.index) : htmlEscape(name)) << ": "
        << t.iteration.size() << " iterations (<a href=\"" << htmlEscape(href) << "\">" << htmlEscape(name)
        << "</a>)</p>\n"
        << traceFigure(t) << "</div>\n";
    }
    s << "</div>\n";
  }

  s << "<h2>Records</h2>\n<ul id=\"records\">\n";
  for (const auto& l : report.records)
    s << "<li><a href=\"" << htmlEscape(l.href) << "\">" << htmlEscape(l.name) << "</a> (" << l.records
      << " records)</li>\n";
  s << "</ul>\n<p class=\"note\">Written by artvs report --html.</p>\n</body>\n</html>\n";
  return s.str();
}

void writeReportHtml(const std::string& out_path, const std::vector<ReportRow>& rows,
                     const std::vector<std::string>& record_paths, const std::string& trace_dir) {
  HtmlReport report;
  report.rows = rows;
  const fs::path base = fs::absolute(out_path).parent_path();
  for (const auto& p : record_paths)
    report.records.push_back({urlPath(relativeTo(p, base)), p, static_cast<int>(readTrialRecords({p}).size())});
  if (!trace_dir.empty()) {
    report.traces = readTraceDir(trace_dir);
    for (const auto& t : report.traces) report.trace_hrefs.push_back(urlPath(relativeTo(t.path, base)));
  }
  const std::string html = reportHtml(report);
  std::error_code ec;
  if (!base.empty()) fs::create_directories(base, ec);  // as sim --out makes its folder
  std::ofstream out(out_path, std::ios::binary);
  if (!out) throw Error("cannot write " + out_path);
  out << html;
  if (!out) throw Error("cannot write " + out_path);
}

}  // namespace artvs
