// artvs report: merges trial JSONL files (shards, several runs) into the Table I layout.
#include <fstream>
#include <iostream>

#include "artvs/benchmark/report.h"
#include "artvs/benchmark/report_html.h"
#include "artvs/core/error.h"
#include "commands.h"

namespace artvs::cli {

void addReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "Summarise trial JSONL files as a Markdown table (and CSV/JSON/HTML)");
  auto files = std::make_shared<std::vector<std::string>>();
  auto csv = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto html = std::make_shared<std::string>();
  auto traces = std::make_shared<std::string>();
  cmd->add_option("files", *files, "JSONL files written by artvs sim")->required()->check(CLI::ExistingFile);
  cmd->add_option("--csv", *csv, "also write the table as CSV");
  cmd->add_option("--json", *json, "also write the table as JSON");
  cmd->add_option("--html", *html,
                  "also write one self-contained HTML page: the table, a convergence figure, the traces, links to "
                  "the records");
  cmd->add_option("--traces", *traces, "with --html: the folder of per-trial trace CSVs (artvs sim --trace DIR)");
  cmd->callback([=] {
    if (!traces->empty() && html->empty()) throw Error("--traces draws into the --html page: give --html too");
    const auto rows = summarise(readTrialRecords(*files));
    std::cout << reportMarkdown(rows);
    for (const auto& r : rows)
      if (r.duplicates) std::cerr << "report: " << r.label << ": dropped " << r.duplicates << " repeated trial(s)\n";
    auto write = [](const std::string& path, const std::string& text) {
      std::ofstream out(path);
      if (!out) throw Error("cannot write " + path);
      out << text;
    };
    if (!csv->empty()) write(*csv, reportCsv(rows));
    if (!json->empty()) write(*json, reportJson(rows).dump(2) + "\n");
    if (!html->empty()) writeReportHtml(*html, rows, *files, *traces);
  });
}

}  // namespace artvs::cli
