#include "artvs/servoing/rotation_alignment.h"

#include <numeric>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/matching/best_buddies.h"

namespace artvs {

cv::Mat rotateImage(const cv::Mat& image, int angle_deg) {
  if (angle_deg % 90 != 0) throw Error("rotateImage: angle must be a multiple of 90 degrees");
  const int a = ((angle_deg % 360) + 360) % 360;
  if (a == 0) return image.clone();
  // Centre of the pixel grid, so that a square image maps exactly onto itself. OpenCV's positive angle is
  // counter-clockwise on screen, ours clockwise: hence -a.
  const cv::Point2f centre(static_cast<float>(image.cols - 1) / 2.0f, static_cast<float>(image.rows - 1) / 2.0f);
  const cv::Mat m = cv::getRotationMatrix2D(centre, -a, 1.0);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(255));
  return out;
}

RotationAlignment alignRotation(Backbone& backbone, const FeatureGrid& desired, const cv::Mat& current,
                                const RotationAlignmentParams& params, Rng& rng) {
  static constexpr int kAngles[] = {0, 90, 180, 270};
  std::vector<cv::Mat> rotated;
  for (const int a : kAngles) rotated.push_back(rotateImage(current, a));
  const std::vector<FeatureGrid> grids = backbone.extract(rotated, params.input);
  if (grids.size() != rotated.size()) throw Error("alignRotation: the backbone returned a wrong number of grids");

  RotationAlignment out;
  for (size_t i = 0; i < grids.size(); ++i) {
    const PatchMatches buddies = bestBuddies(patchSimilarity(desired, grids[i], params.binning));
    const PatchMatches scored =
        params.score == AlignmentScore::SelectedPairs ? sampleMatches(buddies, params.k, rng) : buddies;
    RotationCandidate c{kAngles[i], -1.0, static_cast<int>(buddies.size())};
    if (!scored.empty())
      c.score = std::accumulate(scored.begin(), scored.end(), 0.0,
                                [](double s, const PatchMatch& m) { return s + m.cosine; }) /
                static_cast<double>(scored.size());
    if (out.candidates.empty() || c.score > out.candidates[static_cast<size_t>(out.angle / 90)].score)
      out.angle = c.angle;
    out.candidates.push_back(c);
  }
  return out;
}

}  // namespace artvs
