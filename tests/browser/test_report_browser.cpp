// `artvs report --html` opened in Debian's headless Chromium (issue 43): the page loads without console messages,
// its DOM holds Table I's rows and links, and its screenshot shows the convergence figure's bars at the rates'
// lengths. Chromium is started by path, with its own profile in a temporary folder, and stopped by its PID.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "child_process.h"

namespace fs = std::filesystem;

namespace {

bool runningInCi() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// chromium on PATH, or empty.
std::string findChromium() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && access((dir + "/chromium").c_str(), X_OK) == 0) return dir + "/chromium";
  return "";
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int runArtvs(const std::string& args, std::string& output) {
  const std::string cmd = "timeout 60 " + std::string(ARTVS_BINARY_DIR) + "/bin/artvs " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) output.append(buf.data(), n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The lines Chromium logs for the page's console (--enable-logging=stderr: "...:INFO:CONSOLE:1] "message", source:").
std::vector<std::string> consoleLines(const std::string& log) {
  std::vector<std::string> lines;
  std::stringstream s(log);
  std::string line;
  while (std::getline(s, line))
    if (line.find("CONSOLE") != std::string::npos) lines.push_back(line);
  return lines;
}

// Three rows at known rates (75, 25 and 100 %), one label that must come out escaped, two record files; two trace
// CSVs in the columns `artvs sim --trace` writes; the page one folder below, so that its links climb out of it.
class ReportInChromium : public ::testing::Test {
 protected:
  void SetUp() override {
    chromium_ = findChromium();
    if (chromium_.empty()) {
      if (runningInCi()) FAIL() << "chromium not found on PATH under CI=true (scripts/install-deps.sh installs it)";
      GTEST_SKIP() << "SKIPPED: chromium is not installed (scripts/install-deps.sh installs it); CI=true makes this "
                      "a failure";
    }
    char tmpl[] = "/tmp/artvs_report_browser_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    fs::create_directories(dir_ / "records");
    fs::create_directories(dir_ / "traces");
    const std::vector<std::pair<std::string, int>> rows = {{kOddLabel, 3}, {"orb", 1}, {"oracle", 4}};
    {  // closed before the CLI reads them
      std::ofstream a(dir_ / "records" / "run a.jsonl"), b(dir_ / "records" / "b.jsonl");
      for (const auto& [label, converged] : rows)
        for (int i = 0; i < 4; ++i) {
          const nlohmann::json j = {{"index", i},
                                    {"label", label},
                                    {"perturbed", false},
                                    {"converged", i < converged},
                                    {"iterations", 100 + i},
                                    {"et_cm", 0.5},
                                    {"er_deg", 0.2},
                                    {"compute_s", 1.0},
                                    {"switch_iteration", -1}};
          (label == "orb" ? b : a) << j.dump() << '\n';
        }
    }
    for (int t : {0, 7}) {
      std::ofstream csv(dir_ / "traces" / ("trial_" + std::to_string(t) + ".csv"));
      csv << "iteration,et_cm,er_deg,vx,vy,vz,wx,wy,wz,matches,candidates,phase,mean_px,compute_s,correct\n";
      for (int k = 0; k < 60; ++k)
        csv << k << ',' << 20.0 * std::pow(0.9, k) << ',' << 10.0 * std::pow(0.92, k) << ",0,0,0,0,0,0,50,60,"
            << (k >= 30 ? 1 : 0) << ',' << 80.0 * std::pow(0.9, k) << ",0.01,40\n";
    }
    page_ = dir_ / "page" / "report.html";
    std::string out;
    ASSERT_EQ(runArtvs("report '" + (dir_ / "records" / "run a.jsonl").string() + "' '" +
                           (dir_ / "records" / "b.jsonl").string() + "' --html '" + page_.string() + "' --traces '" +
                           (dir_ / "traces").string() + "'",
                       out),
              0)
        << out;
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // Runs chromium on `page` with `mode` (--screenshot=FILE or --dump-dom); its log (stderr) returned, its standard
  // output in `stdout_path` where given. Fails the test when it does not end by itself within 90 s.
  std::string chromium(const fs::path& page, const std::string& mode, const std::string& stdout_path = "") {
    const fs::path log = dir_ / "chromium.log";
    fs::remove(log);
    artvs::testing::ChildProcess browser(
        {chromium_, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr", "--v=0", "--no-first-run",
         "--hide-scrollbars", "--user-data-dir=" + (dir_ / "profile").string(), "--window-size=1200,1600", mode,
         "file://" + page.string()},
        log.string(), stdout_path);
    const int status = browser.wait(90);
    if (status == -1) {
      browser.stop();
      ADD_FAILURE() << "chromium did not finish in 90 s: " << readFile(log);
    } else {
      EXPECT_EQ(status, 0) << readFile(log);
    }
    return readFile(log);
  }

  static constexpr const char* kOddLabel = "artvs <b>&amp;</b>";
  std::string chromium_;
  fs::path dir_, page_;
};

TEST_F(ReportInChromium, PageLoadsWithoutConsoleMessagesAndShowsTheFigure) {
  const fs::path shot = dir_ / "shot.png";
  const std::string log = chromium(page_, "--screenshot=" + shot.string());
  EXPECT_TRUE(consoleLines(log).empty()) << "console output:\n" << log;

  // The bars: the figure's colour (#e6550d, BGR 13 85 230), one blob per row, top to bottom in the rows' order,
  // starting at one x, as long as their rates.
  const cv::Mat image = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "no screenshot at " << shot;
  EXPECT_EQ(image.cols, 1200);
  cv::Mat mask, labels, stats, centroids;
  cv::inRange(image, cv::Scalar(3, 75, 220), cv::Scalar(23, 95, 240), mask);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids);
  std::vector<cv::Rect> bars;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > 40)
      bars.emplace_back(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                        stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
  std::sort(bars.begin(), bars.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.y < b.y; });
  ASSERT_EQ(bars.size(), 3u) << "bar-coloured regions in the screenshot: " << bars.size();
  const double rates[] = {75, 100, 25};  // first-seen order: "run a.jsonl" (odd label, oracle), then b.jsonl (orb)
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(bars[i].x, bars[0].x, 2) << i;
    EXPECT_NEAR(bars[i].height, bars[0].height, 2) << i;
    EXPECT_GT(bars[i].height, 10) << i;
    EXPECT_NEAR(bars[i].width / static_cast<double>(bars[1].width), rates[i] / 100, 0.02) << i;
  }
  EXPECT_GT(bars[1].width, 300);  // the 100 % bar spans the plot
}

TEST_F(ReportInChromium, DomHoldsTheTableRowsTracesAndLinks) {
  const fs::path dom_path = dir_ / "dom.html";
  const std::string log = chromium(page_, "--dump-dom", dom_path.string());
  EXPECT_TRUE(consoleLines(log).empty()) << "console output:\n" << log;
  const std::string dom = readFile(dom_path);
  ASSERT_NE(dom.find("<table id=\"table-i\">"), std::string::npos) << dom.substr(0, 2000);
  // Table I's header and three rows, the odd label as text (escaped), not markup.
  EXPECT_NE(dom.find("<th>Converged [%] (95% CI)</th>"), std::string::npos);
  const std::string body = dom.substr(dom.find("<tbody>"), dom.find("</tbody>") - dom.find("<tbody>"));
  size_t rows = 0;
  for (size_t p = body.find("<tr>"); p != std::string::npos; p = body.find("<tr>", p + 1)) ++rows;
  EXPECT_EQ(rows, 3u) << body;
  EXPECT_NE(body.find("<td>artvs &lt;b&gt;&amp;amp;&lt;/b&gt;</td>"), std::string::npos) << body;
  EXPECT_EQ(dom.find("<b>"), std::string::npos);
  EXPECT_NE(body.find("<td>orb</td><td>no</td><td class=\"num\">4</td><td class=\"num\">25.0 ("), std::string::npos)
      << body;
  EXPECT_NE(body.find("<td class=\"num\">75.0 ("), std::string::npos) << body;
  EXPECT_NE(body.find("<td class=\"num\">100.0 ("), std::string::npos) << body;
  // Two traces with three curves each, the records linked relative to the page (the space percent-encoded).
  size_t polylines = 0;
  for (size_t p = dom.find("<polyline"); p != std::string::npos; p = dom.find("<polyline", p + 1)) ++polylines;
  EXPECT_EQ(polylines, 6u);
  EXPECT_NE(dom.find("trial 7: 60 iterations"), std::string::npos);
  EXPECT_NE(dom.find("href=\"../records/run%20a.jsonl\""), std::string::npos);
  EXPECT_NE(dom.find("href=\"../records/b.jsonl\""), std::string::npos);
  EXPECT_NE(dom.find("href=\"../traces/trial_0.csv\""), std::string::npos);
  EXPECT_TRUE(fs::exists(page_.parent_path() / "../records/run a.jsonl"));
  // Self-contained: nothing that names another host or loads a file.
  const std::string html = readFile(page_);
  EXPECT_EQ(html.find("://"), std::string::npos);
  EXPECT_EQ(html.find(" src="), std::string::npos);
  EXPECT_EQ(html.find("url("), std::string::npos);
}

// The console check above must be able to fail: the same page with a deliberate script error is caught.
TEST_F(ReportInChromium, ConsoleCheckCatchesADeliberateScriptError) {
  std::string html = readFile(page_);
  html.insert(html.find("</body>"), "<script>throw new Error('deliberate report error');</script>\n");
  const fs::path broken = page_.parent_path() / "broken.html";
  std::ofstream(broken, std::ios::binary) << html;
  const std::vector<std::string> lines = consoleLines(chromium(broken, "--screenshot=" + (dir_ / "b.png").string()));
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("deliberate report error"), std::string::npos) << lines[0];
}

}  // namespace
