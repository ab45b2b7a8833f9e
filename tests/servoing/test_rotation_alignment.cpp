#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/backbone/builtin_backbone.h"
#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/servoing/rotation_alignment.h"
#include "artvs/servoing/vit_methods.h"

using namespace artvs;

namespace {

cv::Mat squarePhotoOrEmpty() {
  const char* path = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";
  if (!std::filesystem::exists(path)) return {};
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  const int s = std::min(img.cols, img.rows);
  return img(cv::Rect((img.cols - s) / 2, (img.rows - s) / 2, s, s)).clone();
}

}  // namespace

TEST(RotateImage, NinetyDegreesIsClockwiseOnScreen) {
  cv::Mat img(5, 5, CV_8UC3, cv::Scalar::all(0));
  img.at<cv::Vec3b>(0, 4) = cv::Vec3b(10, 20, 30);  // top right
  const cv::Mat r = rotateImage(img, 90);
  EXPECT_EQ(r.at<cv::Vec3b>(4, 4), cv::Vec3b(10, 20, 30));  // x towards y: top right -> bottom right
  EXPECT_EQ(rotateImage(img, 180).at<cv::Vec3b>(4, 0), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(rotateImage(img, 270).at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(rotateImage(img, -90).at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  cv::Mat wide(4, 8, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat rw = rotateImage(wide, 90);
  EXPECT_EQ(rw.size(), wide.size());
  EXPECT_EQ(rw.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));  // uncovered corners are white
  EXPECT_ANY_THROW(rotateImage(img, NAN));
}

TEST(RotateImage, AnyAngleTurnsAboutTheCentre) {
  cv::Mat img(101, 101, CV_8UC3, cv::Scalar::all(0));
  cv::circle(img, cv::Point(90, 50), 3, cv::Scalar(0, 0, 200), cv::FILLED);  // on the x axis through the centre
  const cv::Mat r = rotateImage(img, 30);
  // 40 px right of the centre, turned 30 degrees from x towards y: (50 + 40 cos 30, 50 + 40 sin 30).
  const cv::Vec3b at = r.at<cv::Vec3b>(static_cast<int>(std::lround(50 + 40 * 0.5)),
                                       static_cast<int>(std::lround(50 + 40 * std::sqrt(3.0) / 2)));
  EXPECT_GT(at[2], 150);
  EXPECT_EQ(r.at<cv::Vec3b>(50, 90)[2], 0);
  EXPECT_EQ(r.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));  // a corner turned out of view: white
}

TEST(RotationAlignment, UndoesRollsOfEachQuarterTurnWithBuiltinBackbone) {
  const cv::Mat photo = squarePhotoOrEmpty();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  std::shared_ptr<Backbone> backbone = makeBuiltinBackbone();
  for (const AlignmentScore mode :
       {AlignmentScore::SelectedPairs, AlignmentScore::AllBestBuddies, AlignmentScore::Consistent}) {
    VitMethodParams p;
    p.align_score = mode;
    ArtVsMethod method(backbone, p);
    method.setDesired(Frame{photo, cv::Mat(), std::nullopt}, 11);
    for (const int roll : {0, 90, 180, 270}) {
      // The current view is the desired one rotated by `roll`; rotating it by a = -roll restores it.
      const auto a = method.alignRotation(Frame{rotateImage(photo, roll), cv::Mat(), std::nullopt});
      ASSERT_TRUE(a.has_value());
      EXPECT_EQ(a->angle, (360 - roll) % 360) << "roll " << roll << " mode " << alignmentScoreName(mode);
      EXPECT_EQ(a->candidates.size(), 4u);
      EXPECT_EQ(a->spacing, 90);
    }
  }
}

TEST(RotationAlignment, ScoresAllFourAnglesInOneBatch) {
  const cv::Mat photo = squarePhotoOrEmpty();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  auto backbone = makeBuiltinBackbone();
  const FeatureGrid desired = backbone->extract(photo);
  Rng rng(1);
  const RotationAlignment r =
      alignRotation(*backbone, desired, photo.size(), rotateImage(photo, 90), {{256, 256}}, rng);
  ASSERT_EQ(r.candidates.size(), 4u);
  EXPECT_EQ(r.angle, 270);
  for (const auto& c : r.candidates) {
    EXPECT_GT(c.buddies, 0);
    if (c.angle != 270) {
      EXPECT_LT(c.score, r.candidates[3].score);
    }
  }
}

#include <Eigen/Geometry>

#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

TEST(RotationAlignment, UndoesCameraRollsOnRenderedPosterViews) {
  if (!std::filesystem::exists(defaultPosterPath())) GTEST_SKIP() << "default poster not installed";
  const Renderer renderer(loadPosterScene(), simulationCamera());
  const Pose goal = desiredCameraPose();
  std::shared_ptr<Backbone> backbone = makeBuiltinBackbone();
  ArtVsMethod method(backbone);
  method.setDesired(Frame{renderer.render(goal).image, cv::Mat(), std::nullopt}, 5);
  for (const int roll : {0, 90, 180, 270}) {
    // Rolling the camera by r about its optical axis turns the image by -r, so the answer is a = r (the caller then
    // rolls back by -a).
    Pose rolled = goal;
    rolled.linear() = goal.linear() * Eigen::AngleAxisd(roll * EIGEN_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
    const auto a = method.alignRotation(Frame{renderer.render(rolled).image, cv::Mat(), std::nullopt});
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(a->angle, roll) << "camera roll " << roll;
  }
}

// The finer alignment (OURS): 30-degree candidates scored by consistent matches at 512 x 512, refined by the
// matches' similarity transform, recovers rolls far from a quarter turn; the paper's four angles cannot.
TEST(RotationAlignment, FineAlignmentRecoversA37DegreeRoll) {
  if (!std::filesystem::exists(defaultPosterPath())) GTEST_SKIP() << "default poster not installed";
  const Renderer renderer(loadPosterScene(), simulationCamera());
  const Pose goal = desiredCameraPose();
  std::shared_ptr<Backbone> backbone = makeBuiltinBackbone();
  VitMethodParams fine;
  fine.align_spacing = 30;
  fine.align_score = AlignmentScore::Consistent;
  fine.align_refine = true;
  fine.align_size = 512;
  ArtVsMethod method(backbone, fine), paper(backbone);
  const Frame desired{renderer.render(goal).image, cv::Mat(), std::nullopt};
  method.setDesired(desired, 5);
  paper.setDesired(desired, 5);
  for (const double roll : {37.0, -37.0, 143.0, 217.0}) {
    const Pose rolled = rollAboutOpticalAxis(goal, roll * EIGEN_PI / 180.0);
    const Frame current{renderer.render(rolled).image, cv::Mat(), std::nullopt};
    const auto a = method.alignRotation(current);
    ASSERT_TRUE(a.has_value());
    ASSERT_EQ(a->candidates.size(), 12u);
    for (size_t i = 0; i < a->candidates.size(); ++i) EXPECT_EQ(a->candidates[i].angle, 30.0 * i);
    const double wanted = std::fmod(roll + 360, 360);  // a = the camera roll (the caller rolls back by -a)
    const double off = std::remainder(a->angle - wanted, 360.0);
    EXPECT_LE(std::abs(off), a->spacing / 2) << "roll " << roll << ": chose " << a->angle;
    EXPECT_LE(std::abs(off), 3.0) << "roll " << roll << ": the refinement should land within a few degrees";
    EXPECT_NE(a->refinement, 0.0);
    // The quarter turns leave at least 37 degrees.
    const auto q = paper.alignRotation(current);
    EXPECT_GE(std::abs(std::remainder(q->angle - wanted, 360.0)), 36.9) << "roll " << roll;
  }
}

namespace {

// Counts the backbone's batches, passing them on to the built-in backbone.
class BatchCountingBackbone : public Backbone {
 public:
  std::string name() const override { return inner_->name(); }
  int patchSize() const override { return inner_->patchSize(); }
  int nativeSize() const override { return inner_->nativeSize(); }
  int tokenDim() const override { return inner_->tokenDim(); }
  std::vector<FeatureGrid> extract(const std::vector<cv::Mat>& images, cv::Size input) override {
    batch_sizes.push_back(static_cast<int>(images.size()));
    return inner_->extract(images, input);
  }
  std::vector<int> batch_sizes;

 private:
  std::shared_ptr<Backbone> inner_ = makeBuiltinBackbone();
};

}  // namespace

// Rescoring (OURS): the three best candidates are scored again at their refined angles in one more batch, and the
// answer is the best of those and of every candidate's own score; the trial's random stream is left as it was.
TEST(RotationAlignment, RescoringScoresTheBestCandidatesAgainAtTheirRefinedAngles) {
  if (!std::filesystem::exists(defaultPosterPath())) GTEST_SKIP() << "default poster not installed";
  const Renderer renderer(loadPosterScene(), simulationCamera());
  const Pose goal = desiredCameraPose();
  BatchCountingBackbone backbone;
  const cv::Size input(512, 512);
  const cv::Mat desired_image = renderer.render(goal).image;
  const FeatureGrid desired = backbone.extract({desired_image}, input).front();
  RotationAlignmentParams p{input, 48, Binning::LogHierarchy1, AlignmentScore::Consistent, 30, true, 0};
  RotationAlignmentParams rescored = p;
  rescored.rescore = 3;
  for (const double roll : {37.0, 217.0}) {
    const cv::Mat current = renderer.render(rollAboutOpticalAxis(goal, roll * EIGEN_PI / 180.0)).image;
    Rng a(7), b(7);
    backbone.batch_sizes.clear();
    const RotationAlignment plain = alignRotation(backbone, desired, desired_image.size(), current, p, a);
    const RotationAlignment again = alignRotation(backbone, desired, desired_image.size(), current, rescored, b);
    EXPECT_EQ(a.next(), b.next()) << "rescoring drew from the trial's stream";
    // One batch of 12 candidates each, then at most 3 rescored views.
    ASSERT_GE(backbone.batch_sizes.size(), 2u);
    EXPECT_EQ(backbone.batch_sizes[0], 12);
    EXPECT_EQ(backbone.batch_sizes[1], 12);
    if (backbone.batch_sizes.size() == 3) {
      EXPECT_LE(backbone.batch_sizes[2], 3);
    }
    EXPECT_LE(backbone.batch_sizes.size(), 3u);
    int scored_again = 0;
    double best = -1;
    for (size_t i = 0; i < again.candidates.size(); ++i) {
      const RotationCandidate& c = again.candidates[i];
      EXPECT_EQ(c.score, plain.candidates[i].score) << "candidate scores are those without rescoring";
      EXPECT_EQ(plain.candidates[i].refined_score, -1.0);
      if (c.refined_score >= 0) ++scored_again;
      if (c.refined == c.angle && c.refined_score >= 0) {
        EXPECT_EQ(c.refined_score, c.score);
      }
      best = std::max({best, c.score, c.refined_score});
    }
    EXPECT_EQ(scored_again, 3);
    // The answer is the angle (own or refined) of the highest score, and it still recovers the roll.
    bool found = false;
    for (const RotationCandidate& c : again.candidates)
      found =
          found || (c.refined_score == best && again.angle == c.refined) || (c.score == best && again.angle == c.angle);
    EXPECT_TRUE(found) << "chose " << again.angle;
    EXPECT_LE(std::abs(std::remainder(again.angle - roll, 360.0)), 3.0) << "roll " << roll;
  }
}

TEST(RotationAlignment, RescoringNeedsTheRefinement) {
  RotationAlignmentParams p;
  p.rescore = 3;
  EXPECT_THROW(validate(p), Error);
  p.refine = true;
  EXPECT_NO_THROW(validate(p));
  p.rescore = -1;
  EXPECT_THROW(validate(p), Error);
  VitMethodParams v;
  applyAlignmentPreset("fine-1024-rescored", v);
  EXPECT_EQ(v.align_rescore, 3);
  EXPECT_EQ(v.align_size, 1024);
  applyAlignmentPreset("fine-1024", v);
  EXPECT_EQ(v.align_rescore, 0) << "a preset sets every alignment key";
}

TEST(RotationAlignment, EveryListedPresetAppliesAndAnUnknownOneNamesThem) {
  VitMethodParams v;
  for (const std::string& name : alignmentPresetNames()) EXPECT_NO_THROW(applyAlignmentPreset(name, v)) << name;
  try {
    applyAlignmentPreset("finest", v);
    FAIL() << "an unknown preset must be refused";
  } catch (const Error& e) {
    for (const std::string& name : alignmentPresetNames())
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos);
  }
}

TEST(RotationAlignment, RejectsASpacingThatDoesNotDivide360) {
  for (const double bad : {0.0, -30.0, 7.0, 400.0, std::nan("")}) {
    RotationAlignmentParams p;
    p.spacing_deg = bad;
    EXPECT_THROW(validate(p), Error) << bad;
    VitMethodParams v;
    v.align_spacing = bad;
    EXPECT_THROW(validate(v), Error) << bad;
  }
  VitMethodParams v;
  v.align_size = 500;  // not a multiple of the built-in patch size 16
  EXPECT_THROW(ArtVsMethod(makeBuiltinBackbone(), v), Error);
  v.align_size = -16;
  EXPECT_THROW(validate(v), Error);
}
