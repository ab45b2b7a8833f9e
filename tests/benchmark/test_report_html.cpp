// The HTML report (report_html.h) without a browser: the same cells as the Markdown table, escaped; one bar per row;
// trace CSVs read by column name; bad traces and options are clear errors from the library and the CLI.
#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "artvs/benchmark/report.h"
#include "artvs/benchmark/report_html.h"
#include "common/run_artvs.h"
#include "common/temp_dir.h"
#include "common/test_support.h"

using namespace artvs;
namespace fs = std::filesystem;

namespace {

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

nlohmann::json record(int index, const std::string& label, bool converged) {
  return {{"index", index},    {"label", label}, {"perturbed", false}, {"converged", converged},
          {"iterations", 100}, {"et_cm", 0.5},   {"er_deg", 0.25},     {"compute_s", 2.0}};
}

using artvs::test::TempDir;

const char* kTraceHeader =
    "iteration,et_cm,er_deg,vx,vy,vz,wx,wy,wz,matches,candidates,phase,mean_px,compute_s,correct\n";

using artvs::test::CliRun;
using artvs::test::runArtvs;

}  // namespace

TEST(ReportHtml, EscapesTextForContentAndAttributes) {
  EXPECT_EQ(htmlEscape("<a href=\"x\">'&'</a>"), "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
  EXPECT_EQ(htmlEscape("plain 1.5 +- 0.2"), "plain 1.5 +- 0.2");
}

TEST(ReportHtml, TableHoldsTheMarkdownCellsEscapedAndOneBarPerRow) {
  std::vector<nlohmann::json> recs;
  for (int i = 0; i < 4; ++i) {
    recs.push_back(record(i, "orb", i < 1));
    recs.push_back(record(i, "<script>alert(1)</script>", i < 3));
  }
  HtmlReport report;
  report.rows = summarise(recs);
  report.records = {{"../run%20a.jsonl", "run a.jsonl", 8}};
  const std::string html = reportHtml(report);
  for (const auto& column : reportColumns())
    EXPECT_NE(html.find("<th>" + htmlEscape(column) + "</th>"), std::string::npos) << column;
  for (const auto& row : report.rows)
    for (const auto& cell : reportCells(row, report.rows))
      EXPECT_NE(html.find(htmlEscape(cell).append("</td>")), std::string::npos) << cell;
  EXPECT_EQ(html.find("<script"), std::string::npos) << "a label became markup";
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_EQ(count(html, "<rect class=\"bar\""), 2u);
  EXPECT_EQ(count(html, "<tr>"), 3u);  // header and two rows
  EXPECT_NE(html.find("<a href=\"../run%20a.jsonl\">run a.jsonl</a> (8 records)"), std::string::npos);
  EXPECT_EQ(html.find("://"), std::string::npos);
  EXPECT_EQ(html.find("<polyline"), std::string::npos);  // no traces given
  // The Markdown table is the same cells (reportCells), so the two cannot drift apart.
  EXPECT_NE(reportMarkdown(report.rows).find("| orb | no | 4 | 25.0 ("), std::string::npos);
}

TEST(ReportHtml, TracesAreReadByColumnNameAndDrawnPerTrial) {
  const TempDir temp("traces");
  const fs::path& d = temp.path;
  {
    std::ofstream a(d / "trial_12.csv"), b(d / "trial_3.csv"), other(d / "notes.csv");
    a << kTraceHeader;
    for (int k = 0; k < 5; ++k) a << k << ",10,5,0,0,0,0,0,0,20,30," << (k >= 2) << ",8,0.01,20\n";
    // Another column order and an extra column (the camera clock's): found by name.
    b << "phase,iteration,mean_px,er_deg,et_cm,frame\n0,0,0,2,4,0\n1,1,3,1,2,1\n";
    other << "not,a,trace\n";
  }
  const std::vector<TrialTrace> traces = readTraceDir(d.string());
  ASSERT_EQ(traces.size(), 2u);
  EXPECT_EQ(traces[0].index, 3);
  EXPECT_EQ(traces[1].index, 12);
  EXPECT_EQ(traces[0].et_cm, (std::vector<double>{4, 2}));
  EXPECT_EQ(traces[0].mean_px, (std::vector<double>{0, 3}));
  EXPECT_EQ(traces[1].phase, (std::vector<int>{0, 0, 1, 1, 1}));
  HtmlReport report;
  report.traces = traces;
  const std::string html = reportHtml(report);
  EXPECT_NE(html.find("trial 3: 2 iterations"), std::string::npos);
  EXPECT_NE(html.find("trial 12: 5 iterations"), std::string::npos);
  // trial 12: three curves; trial 3: et and er, and mean px with its zero left out (one point on a log scale).
  EXPECT_EQ(count(html, "<polyline"), 6u);
  EXPECT_EQ(count(html, ">tiled</text>"), 2u);
}

TEST(ReportHtml, BadTracesAreErrorsNamingFileAndLine) {
  const TempDir temp("bad");
  const fs::path& d = temp.path;
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(d / name) << text;
    return (d / name).string();
  };
  artvs::test::expectErrorMentioning([&] { readTraceCsv((d / "absent.csv").string()); }, "cannot read trace");
  artvs::test::expectErrorMentioning([&] { readTraceCsv(write("empty.csv", "")); }, "empty");
  artvs::test::expectErrorMentioning([&] { readTraceCsv(write("cols.csv", "iteration,et_cm,er_deg,phase\n")); },
                                     "no column 'mean_px'");
  artvs::test::expectErrorMentioning(
      [&] {
        readTraceCsv(write(
            "cell.csv", std::string(kTraceHeader) + "0,1,1,0,0,0,0,0,0,1,1,0,1,0,1\n1,x1,1,0,0,0,0,0,0,1,1,0,1,0,1\n"));
      },
      "cell.csv:3: et_cm 'x1' is not a number");
  artvs::test::expectErrorMentioning([&] { readTraceCsv(write("short.csv", std::string(kTraceHeader) + "0,1,1\n")); },
                                     "short.csv:2: 3 cells");
  artvs::test::expectErrorMentioning([&] { readTraceDir((d / "none").string()); }, "no folder");
  fs::create_directories(d / "empty_dir");
  artvs::test::expectErrorMentioning([&] { readTraceDir((d / "empty_dir").string()); }, "no trial_<index>.csv");
}

TEST(ReportHtml, CliRejectsBadInputWithAClearMessage) {
  const TempDir temp("cli");
  const fs::path& d = temp.path;
  {
    std::ofstream rec(d / "r.jsonl");
    rec << record(0, "orb", true).dump() << '\n';
    fs::create_directories(d / "traces");
    std::ofstream(d / "traces" / "trial_0.csv") << kTraceHeader << "0,nan?,1,0,0,0,0,0,0,1,1,0,1,0,1\n";
  }
  const std::string rec = (d / "r.jsonl").string();
  auto expectError = [](const CliRun& r, const std::string& needle) {
    EXPECT_NE(r.code, 0) << r.output;
    EXPECT_LT(r.code, 128) << "crashed: " << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
  };
  expectError(runArtvs("report " + rec + " --traces " + (d / "traces").string()), "give --html too");
  expectError(runArtvs("report " + rec + " --html " + (d / "r.html").string() + " --traces " + (d / "nope").string()),
              "no folder");
  expectError(runArtvs("report " + rec + " --html " + (d / "r.html").string() + " --traces " + (d / "traces").string()),
              "trial_0.csv:2: et_cm 'nan?' is not a number");
  expectError(runArtvs("report " + (d / "missing.jsonl").string() + " --html " + (d / "r.html").string()),
              "missing.jsonl");
  expectError(runArtvs("report " + rec + " --html /proc/artvs-no-such/r.html"), "cannot write");
  // And the good path writes a page beside the records.
  const CliRun ok = runArtvs("report " + rec + " --html " + (d / "page" / "r.html").string());
  EXPECT_EQ(ok.code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(d / "page" / "r.html"));
}
