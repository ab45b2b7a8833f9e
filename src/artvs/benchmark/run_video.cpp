#include "artvs/benchmark/run_video.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/live/match_overlay.h"

namespace artvs {

namespace {

constexpr int kPanelHeight = 360;  // three panels side by side stay within 1440 px for the 4:3 simulation camera

int panelWidth(cv::Size image) {
  const int w = static_cast<int>(std::lround(kPanelHeight * static_cast<double>(image.width) / image.height));
  return std::max(2, w + (w % 2));
}

cv::Mat asBgr(const cv::Mat& image) {
  if (image.channels() == 3) return image;
  cv::Mat bgr;
  cv::cvtColor(image, bgr, image.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  return bgr;
}

// White text with a dark outline: readable on the poster's light and dark parts alike.
void label(cv::Mat& img, const std::string& text, cv::Point at, double scale = 0.5) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

struct Series {
  const char* name;
  double IterationTrace::*value;
  cv::Scalar colour;  // BGR
};

// The error curves so far on a log scale: translation, rotation and mean pixel error; the x axis grows with the run.
void drawCurves(cv::Mat& panel, const std::vector<IterationTrace>& history) {
  panel.setTo(cv::Scalar(255, 255, 255));
  const Series series[] = {{"et [cm]", &IterationTrace::et_cm, {180, 119, 31}},
                           {"er [deg]", &IterationTrace::er_deg, {44, 160, 44}},
                           {"mean px", &IterationTrace::mean_px, {148, 50, 123}}};  // as the HTML report's
  const cv::Rect plot(48, 34, panel.cols - 60, panel.rows - 34 - 36);
  // Decades spanning every positive value so far (at least one decade); zeros (no matches) leave a gap.
  double lo = INFINITY, hi = -INFINITY;
  for (const auto& s : series)
    for (const auto& t : history)
      if (t.*s.value > 0) lo = std::min(lo, t.*s.value), hi = std::max(hi, t.*s.value);
  if (!std::isfinite(lo)) lo = 0.1, hi = 10;
  const int d0 = static_cast<int>(std::floor(std::log10(lo))), d1 = std::max(d0 + 1, int(std::ceil(std::log10(hi))));
  const int n = std::max<int>(20, static_cast<int>(history.size()));
  auto x = [&](int i) { return plot.x + static_cast<int>(std::lround(plot.width * i / double(n - 1))); };
  auto y = [&](double v) {
    return plot.y + plot.height - static_cast<int>(std::lround(plot.height * (std::log10(v) - d0) / (d1 - d0)));
  };
  const cv::Scalar grid(220, 220, 220), ink(60, 60, 60);
  for (int d = d0; d <= d1; ++d) {
    const int yy = y(std::pow(10.0, d));
    cv::line(panel, {plot.x, yy}, {plot.x + plot.width, yy}, grid, 1);
    char text[16];
    std::snprintf(text, sizeof text, "1e%d", d);
    cv::putText(panel, text, {4, yy + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.38, ink, 1, cv::LINE_AA);
  }
  cv::rectangle(panel, plot, ink, 1);
  cv::putText(panel, "iteration", {plot.x + plot.width / 2 - 30, panel.rows - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.42, ink,
              1, cv::LINE_AA);
  cv::putText(panel, "0", {plot.x, plot.y + plot.height + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.38, ink, 1, cv::LINE_AA);
  cv::putText(panel, std::to_string(n - 1), {plot.x + plot.width - 24, plot.y + plot.height + 14},
              cv::FONT_HERSHEY_SIMPLEX, 0.38, ink, 1, cv::LINE_AA);
  int legend_x = plot.x;
  for (const auto& s : series) {
    cv::line(panel, {legend_x, 18}, {legend_x + 18, 18}, s.colour, 2, cv::LINE_AA);
    cv::putText(panel, s.name, {legend_x + 22, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.42, ink, 1, cv::LINE_AA);
    legend_x += 120;
    std::vector<cv::Point> run;
    auto flush = [&] {
      if (run.size() == 1) cv::circle(panel, run[0], 1, s.colour, -1);
      if (run.size() > 1) cv::polylines(panel, run, false, s.colour, 2, cv::LINE_AA);
      run.clear();
    };
    for (size_t i = 0; i < history.size(); ++i) {
      const double v = history[i].*s.value;
      if (v > 0) run.emplace_back(x(static_cast<int>(i)), y(v));
      else flush();
    }
    flush();
  }
}

}  // namespace

cv::Size runVideoFrameSize(cv::Size image) {
  if (image.width <= 0 || image.height <= 0) throw Error("run video: empty camera image size");
  return {3 * panelWidth(image), kPanelHeight};
}

cv::Mat runVideoFrame(const IterationView& view, const std::vector<IterationTrace>& history, const std::string& title) {
  const cv::Size image = view.current.size();
  const int pw = panelWidth(image);
  cv::Mat desired, current;
  cv::resize(asBgr(view.desired), desired, {pw, kPanelHeight}, 0, 0, cv::INTER_AREA);
  cv::resize(asBgr(view.current), current, {pw, kPanelHeight}, 0, 0, cv::INTER_AREA);
  // The matches drawn on the small panels, so that lines stay one pixel wide instead of thinning out in a downscale.
  const double sx = static_cast<double>(pw) / image.width, sy = static_cast<double>(kPanelHeight) / image.height;
  const double dsx = static_cast<double>(pw) / view.desired.cols,
               dsy = static_cast<double>(kPanelHeight) / view.desired.rows;
  Correspondences small = view.matches;
  for (auto& m : small) {
    m.current = {m.current.x() * sx, m.current.y() * sy};
    m.desired = {m.desired.x() * dsx, m.desired.y() * dsy};
  }
  const cv::Mat overlay = drawMatchOverlay(desired, current, small);
  cv::Mat frame(kPanelHeight, 3 * pw, CV_8UC3);
  overlay.copyTo(frame(cv::Rect(0, 0, 2 * pw, kPanelHeight)));
  cv::Mat curves = frame(cv::Rect(2 * pw, 0, pw, kPanelHeight));
  drawCurves(curves, history);
  const IterationTrace& t = view.trace;
  char status[160];
  std::snprintf(status, sizeof status, "iteration %d  phase %s  et %.2f cm  er %.2f deg", t.iteration,
                phaseName(static_cast<Phase>(t.phase)), t.et_cm, t.er_deg);
  label(frame, "desired" + (title.empty() ? std::string() : ": " + title), {8, 20});
  label(frame, "current: " + std::to_string(view.matches.size()) + " matches", {pw + 8, 20});
  label(frame, status, {8, kPanelHeight - 10});
  return frame;
}

RunVideoWriter::RunVideoWriter(const std::string& path, cv::Size image, const std::string& title, double fps)
    : title_(title), image_(image), size_(runVideoFrameSize(image)) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".mp4") throw Error("--video: '" + path + "' must end in .mp4");
  // Its folder made as --out and --trace make theirs.
  const auto parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) throw Error("--video: cannot make the folder " + parent.string() + " (" + ec.message() + ")");
  if (!writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, size_) ||
      !writer_.isOpened())
    throw Error("--video: OpenCV cannot write " + path +
                " (MPEG-4 'mp4v' through its FFmpeg backend, which Debian's libopencv-videoio has)");
}

void RunVideoWriter::add(const IterationView& view) {
  if (view.current.size() != image_)
    throw Error("run video: a " + std::to_string(view.current.cols) + "x" + std::to_string(view.current.rows) +
                " image in a video of " + std::to_string(image_.width) + "x" + std::to_string(image_.height));
  history_.push_back(view.trace);
  writer_.write(runVideoFrame(view, history_, title_));
}

}  // namespace artvs
