#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/box_tracker.h"
#include "artvs/roi/roi_box.h"
#include "artvs/roi/roi_tracking.h"

using namespace artvs;

namespace {

const char* kBackground = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.ppm";
const char* kTarget = "/usr/share/visp-images-data/ViSP-images/Solvay/Solvay_conference_1927_Version2_2126x1463.png";

// A 640 x 480 scene: the Klimt painting as background, a 160 x 120 crop of the Solvay photograph as the target,
// moved from frame to frame by a known homography (translation, growing scale, turning rotation).
class MovingTarget {
 public:
  MovingTarget() {
    cv::Mat bg = cv::imread(kBackground, cv::IMREAD_COLOR);
    cv::Mat tg = cv::imread(kTarget, cv::IMREAD_COLOR);
    if (bg.empty() || tg.empty()) return;
    cv::resize(bg, background_, {640, 480}, 0, 0, cv::INTER_AREA);
    cv::resize(tg(cv::Rect(700, 300, 640, 480)), target_, {160, 120}, 0, 0, cv::INTER_AREA);
  }
  bool ok() const { return !background_.empty(); }

  // Target-to-image homography of frame t: about its centre, turned by 0.2 deg, grown by 0.6 % and moved
  // (5, 2.5) px per frame, starting at (120, 100).
  cv::Matx33d homography(int t) const {
    const double a = 0.2 * t * CV_PI / 180, s = 1 + 0.006 * t;
    const cv::Matx33d to_centre(1, 0, -80, 0, 1, -60, 0, 0, 1);
    const cv::Matx33d turn(s * std::cos(a), -s * std::sin(a), 0, s * std::sin(a), s * std::cos(a), 0, 0, 0, 1);
    const cv::Matx33d place(1, 0, 200 + 5.0 * t, 0, 1, 160 + 2.5 * t, 0, 0, 1);
    return place * turn * to_centre;
  }

  cv::Mat frame(int t) const { return frameAt(homography(t)); }
  cv::Rect2d box(int t) const { return boxOf(homography(t)); }

  cv::Mat frameAt(const cv::Matx33d& h) const {
    cv::Mat out = background_.clone(), warped, mask;
    cv::warpPerspective(target_, warped, cv::Mat(h), out.size());
    cv::warpPerspective(cv::Mat(target_.size(), CV_8UC1, cv::Scalar(255)), mask, cv::Mat(h), out.size(),
                        cv::INTER_NEAREST);
    warped.copyTo(out, mask);
    return out;
  }
  cv::Rect2d boxOf(const cv::Matx33d& h) const {
    std::vector<cv::Point2d> corners{{0, 0}, {160, 0}, {160, 120}, {0, 120}}, moved;
    cv::perspectiveTransform(corners, moved, cv::Mat(h));
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const cv::Point2d& p : moved) {
      x0 = std::min(x0, p.x);
      y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x);
      y1 = std::max(y1, p.y);
    }
    return {x0, y0, x1 - x0, y1 - y0};
  }

 private:
  cv::Mat background_, target_;
};

// A tracker that follows a script: the given boxes, nullopt where it "loses" the target.
class ScriptedTracker : public BoxTracker {
 public:
  explicit ScriptedTracker(std::vector<std::optional<cv::Rect2d>> script) : script_(std::move(script)) {}
  std::string name() const override { return "scripted"; }
  void init(const cv::Mat&, const cv::Rect2d& box) override { inits.push_back(box); }
  std::optional<cv::Rect2d> update(const cv::Mat&) override {
    return step_ < script_.size() ? script_[step_++] : std::nullopt;
  }
  std::vector<cv::Rect2d> inits;

 private:
  std::vector<std::optional<cv::Rect2d>> script_;
  size_t step_ = 0;
};

// A detector that answers from a list (one answer per call; the last repeats).
class ListedDetector : public TargetDetector {
 public:
  explicit ListedDetector(std::vector<std::vector<Detection>> answers) : answers_(std::move(answers)) {}
  std::string name() const override { return "listed"; }
  std::vector<Detection> detect(const cv::Mat&, const std::string& prompt) override {
    prompts.push_back(prompt);
    ++calls;
    if (fail) throw Error("listed detector: told to fail");
    return answers_[std::min(static_cast<size_t>(calls - 1), answers_.size() - 1)];
  }
  int calls = 0;
  bool fail = false;
  std::vector<std::string> prompts;

 private:
  std::vector<std::vector<Detection>> answers_;
};

}  // namespace

TEST(BoxTracker, NamesParseBackAndUnknownIsAnError) {
  for (TrackerKind k : allTrackerKinds()) EXPECT_EQ(parseTrackerKind(trackerName(k)), k);
  EXPECT_THROW(parseTrackerKind("lighttrack"), Error);
}

// Each tracker follows the target for 24 frames of a known homography (14 % growth, 4.8 deg turn, 120 px). Measured
// mean / final IoU: CSRT 0.79 / 0.67, KCF 0.77 / 0.65, MIL 0.80 / 0.65 (both keep their box size, so the growth
// costs them overlap), flow 0.92 / 0.86; the thresholds leave about 0.1 of margin.
TEST(BoxTracker, EachTrackerFollowsABoxMovedByAKnownHomography) {
  const MovingTarget scene;
  if (!scene.ok()) GTEST_SKIP() << "visp-images-data not installed";
  struct Expect {
    TrackerKind kind;
    double mean_iou, final_iou;
  };
  for (const Expect& e : {Expect{TrackerKind::Csrt, 0.7, 0.55}, Expect{TrackerKind::Kcf, 0.65, 0.55},
                          Expect{TrackerKind::Mil, 0.65, 0.55}, Expect{TrackerKind::OpticalFlow, 0.85, 0.75}}) {
    auto tracker = makeBoxTracker(e.kind);
    tracker->init(scene.frame(0), scene.box(0));
    double sum = 0, last = 0;
    const int frames = 24;
    for (int t = 1; t <= frames; ++t) {
      const auto box = tracker->update(scene.frame(t));
      ASSERT_TRUE(box) << trackerName(e.kind) << " lost the target at frame " << t;
      last = boxIou(*box, scene.box(t));
      sum += last;
    }
    EXPECT_GE(sum / frames, e.mean_iou) << trackerName(e.kind);
    EXPECT_GE(last, e.final_iou) << trackerName(e.kind);
    std::cout << trackerName(e.kind) << ": mean IoU " << sum / frames << ", final " << last << "\n";
  }
}

TEST(BoxTracker, BadInputIsAnError) {
  for (TrackerKind k : allTrackerKinds()) {
    auto tracker = makeBoxTracker(k);
    EXPECT_THROW(tracker->init(cv::Mat(), {0, 0, 10, 10}), Error) << trackerName(k);
    EXPECT_THROW(tracker->init(cv::Mat::zeros(100, 100, CV_8UC3), {200, 200, 10, 10}), Error) << trackerName(k);
    EXPECT_THROW(tracker->init(cv::Mat::zeros(100, 100, CV_32FC1), {0, 0, 10, 10}), Error) << trackerName(k);
    EXPECT_FALSE(tracker->update(cv::Mat::zeros(100, 100, CV_8UC3))) << trackerName(k) << ": never started";
  }
}

TEST(BoxTracker, FlowTrackerReportsLossWhenTheTargetLeaves) {
  const MovingTarget scene;
  if (!scene.ok()) GTEST_SKIP() << "visp-images-data not installed";
  auto tracker = makeBoxTracker(TrackerKind::OpticalFlow);
  tracker->init(scene.frame(0), scene.box(0));
  // The target jumps 300 px away: the box's corners find nothing to follow.
  const cv::Matx33d far = cv::Matx33d(1, 0, 300, 0, 1, 0, 0, 0, 1) * scene.homography(0);
  cv::Mat gone = scene.frameAt(far);
  gone(cv::Rect(100, 80, 240, 220)).setTo(cv::Scalar(128, 128, 128));  // and a flat patch where it was
  EXPECT_FALSE(tracker->update(gone));
}

TEST(ChooseDetection, ProximityWeighsSevenTenthsAndScoreThreeTenths) {
  const cv::Size image(1000, 1000);  // diagonal 1414.2
  const cv::Rect2d last(100, 100, 100, 100);
  // A near weak detection against a far strong one: 0.7 * 0.95 + 0.3 * 0.4 = 0.785 beats 0.7 * 0.5 + 0.3 * 1.0 = 0.65.
  const double near_shift = 0.05 * std::hypot(1000, 1000), far_shift = 0.5 * std::hypot(1000, 1000);
  const std::vector<Detection> d{{{100 + far_shift, 100, 100, 100}, 1.0, {}},
                                 {{100 + near_shift, 100, 100, 100}, 0.4, {}}};
  EXPECT_NEAR(boxProximity(d[1].box, last, image), 0.95, 1e-12);
  EXPECT_NEAR(boxProximity(d[0].box, last, image), 0.5, 1e-12);
  EXPECT_EQ(chooseDetection(d, last, image), 1u);
  EXPECT_EQ(chooseDetection(d, std::nullopt, image), 0u);  // no last box: the score alone
  EXPECT_EQ(chooseDetection(d, last, image, 0.0), 0u);     // weight 0: the score alone
  EXPECT_THROW(chooseDetection({}, last, image), Error);
}

TEST(RoiTracking, ForcedLossIsReDetectedAndTheTrackerRestarted) {
  const cv::Mat frame = cv::Mat::zeros(480, 640, CV_8UC3);
  auto scripted = std::make_unique<ScriptedTracker>(
      std::vector<std::optional<cv::Rect2d>>{cv::Rect2d(100, 100, 50, 50), std::nullopt, cv::Rect2d(110, 100, 50, 50)});
  ScriptedTracker* tracker = scripted.get();
  // Two detections after the loss: the near one wins over the surer far one.
  auto detector = std::make_shared<ListedDetector>(
      std::vector<std::vector<Detection>>{{{{500, 400, 50, 50}, 0.9, {}}, {{105, 100, 50, 50}, 0.6, {}}}});
  RoiTrackingParams params;
  params.prompt = "the red mug";
  RoiTracking roi(std::move(scripted), detector, params);
  roi.start(frame, {95, 100, 50, 50});
  RoiUpdate u = roi.update(frame);
  EXPECT_EQ(u.source, RoiSource::Tracker);
  EXPECT_EQ(*u.box, cv::Rect2d(100, 100, 50, 50));
  u = roi.update(frame);  // the tracker loses the target: re-detected
  EXPECT_EQ(u.source, RoiSource::Detector);
  EXPECT_EQ(*u.box, cv::Rect2d(105, 100, 50, 50));
  EXPECT_NE(u.reason.find("lost"), std::string::npos) << u.reason;
  ASSERT_EQ(tracker->inits.size(), 2u);  // restarted on the detection
  EXPECT_EQ(tracker->inits[1], cv::Rect2d(105, 100, 50, 50));
  EXPECT_EQ(detector->prompts.front(), "the red mug");
  EXPECT_EQ(roi.redetections(), 1);
  u = roi.update(frame);
  EXPECT_EQ(u.source, RoiSource::Tracker);
}

TEST(RoiTracking, CachedBoxForTenFramesThenLost) {
  const cv::Mat frame = cv::Mat::zeros(480, 640, CV_8UC3);
  auto detector = std::make_shared<ListedDetector>(std::vector<std::vector<Detection>>{{}});
  RoiTracking roi(std::make_unique<ScriptedTracker>(std::vector<std::optional<cv::Rect2d>>{}), detector);
  roi.start(frame, {100, 100, 50, 50});
  for (int i = 0; i < 10; ++i) {
    const RoiUpdate u = roi.update(frame);
    EXPECT_EQ(u.source, RoiSource::Cached) << i;
    EXPECT_EQ(*u.box, cv::Rect2d(100, 100, 50, 50));
    EXPECT_NE(u.reason.find("found no target"), std::string::npos) << u.reason;
  }
  const RoiUpdate lost = roi.update(frame);
  EXPECT_EQ(lost.source, RoiSource::Lost);
  EXPECT_FALSE(lost.box);
  EXPECT_EQ(detector->calls, 11);  // it kept trying to detect
}

TEST(RoiTracking, DetectorErrorsAndDegenerateBoxesFallBack) {
  const cv::Mat frame = cv::Mat::zeros(480, 640, CV_8UC3);
  auto detector =
      std::make_shared<ListedDetector>(std::vector<std::vector<Detection>>{{{{300, 300, 40, 40}, 0.8, {}}}});
  // The tracker's box collapses to 2 px wide, then jumps to 10x the area.
  RoiTracking roi(std::make_unique<ScriptedTracker>(std::vector<std::optional<cv::Rect2d>>{
                      cv::Rect2d(100, 100, 2, 50), cv::Rect2d(300, 300, 40, 40), cv::Rect2d(200, 200, 130, 130)}),
                  detector);
  roi.start(frame, {100, 100, 50, 50});
  RoiUpdate u = roi.update(frame);
  EXPECT_EQ(u.source, RoiSource::Detector);
  EXPECT_NE(u.reason.find("degenerated"), std::string::npos) << u.reason;
  EXPECT_EQ(roi.update(frame).source, RoiSource::Tracker);
  u = roi.update(frame);
  EXPECT_EQ(u.source, RoiSource::Detector);
  EXPECT_NE(u.reason.find("area"), std::string::npos) << u.reason;
  detector->fail = true;  // a crashed detector: the cached box, with the detector's message
  u = roi.update(frame);
  EXPECT_EQ(u.source, RoiSource::Cached);
  EXPECT_NE(u.reason.find("told to fail"), std::string::npos) << u.reason;
}

TEST(RoiTracking, RealTrackerWithForcedLossIsRecoveredByReDetection) {
  const MovingTarget scene;
  if (!scene.ok()) GTEST_SKIP() << "visp-images-data not installed";
  // The target teleports 300 px right at frame 6; the detector (exact boxes here) finds it there.
  const cv::Matx33d jump(1, 0, 300, 0, 1, 0, 0, 0, 1);
  auto truth = [&](int t) { return t < 6 ? scene.homography(t) : jump * scene.homography(t); };
  auto detector =
      std::make_shared<ListedDetector>(std::vector<std::vector<Detection>>{{{scene.boxOf(truth(6)), 0.9, {}}}});
  RoiTracking roi(makeBoxTracker(TrackerKind::OpticalFlow), detector);
  roi.start(scene.frameAt(truth(0)), scene.boxOf(truth(0)));
  for (int t = 1; t < 12; ++t) {
    const RoiUpdate u = roi.update(scene.frameAt(truth(t)));
    ASSERT_TRUE(u.box) << t;
    EXPECT_EQ(u.source, t == 6 ? RoiSource::Detector : RoiSource::Tracker) << t << ": " << u.reason;
    EXPECT_GT(boxIou(*u.box, scene.boxOf(truth(t))), 0.7) << t;
  }
  EXPECT_EQ(roi.redetections(), 1);
}
