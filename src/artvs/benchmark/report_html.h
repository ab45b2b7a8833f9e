#pragma once
// `artvs report --html`: one self-contained HTML page (inline CSS and SVG, no script, nothing fetched): Table I as
// reportMarkdown lays it out, the convergence rates with their 95% intervals as a bar chart, each trial's error
// curves from its trace CSV (`artvs sim --trace`), and links to the record files.
#include <string>
#include <vector>

#include "artvs/benchmark/report.h"

namespace artvs {

// One trial's per-iteration trace as `artvs sim --trace DIR` writes it (DIR/trial_<index>.csv).
struct TrialTrace {
  std::string path;
  int index = -1;  // from the file name trial_<index>.csv; -1 for another name
  std::vector<int> iteration, phase;
  std::vector<double> et_cm, er_deg, mean_px;
};

// Needs the columns iteration, et_cm, er_deg, phase and mean_px (others are ignored); Error naming the file (and the
// line) when it cannot be read, lacks a column or holds a cell that is not a number.
TrialTrace readTraceCsv(const std::string& path);
// Every trial_<index>.csv in `dir`, by index; Error when `dir` is no folder or holds none.
std::vector<TrialTrace> readTraceDir(const std::string& dir);

// Text for HTML content and attribute values: & < > " ' as entities.
std::string htmlEscape(const std::string& text);

struct HtmlReport {
  std::string title = "ART-VS report";
  std::vector<ReportRow> rows;
  struct Link {
    std::string href, name;  // href relative to the page
    int records = 0;
  };
  std::vector<Link> records;  // the JSONL files the rows come from
  std::vector<TrialTrace> traces;
  std::vector<std::string> trace_hrefs;  // one per trace
};

std::string reportHtml(const HtmlReport& report);

// Writes the page for `rows` (summarised from `record_paths`) to `out_path`, with the traces of `trace_dir` when
// it is not empty; links relative to the page's folder. Error when a file cannot be read or written.
void writeReportHtml(const std::string& out_path, const std::vector<ReportRow>& rows,
                     const std::vector<std::string>& record_paths, const std::string& trace_dir = "");

}  // namespace artvs
