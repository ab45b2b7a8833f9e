#include "artvs/servoing/rotation_alignment.h"

#include <cmath>
#include <numeric>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/matching/best_buddies.h"

namespace artvs {

namespace {

double wrapDegrees(double a) {  // to [0, 360)
  a = std::fmod(a, 360.0);
  return a < 0 ? a + 360.0 : (a >= 360.0 ? 0.0 : a);
}

// The best buddies' patch centres in original-image pixels, and the similarity (RANSAC, one patch of tolerance)
// taking the current ones onto the desired ones.
struct SimilarityFit {
  cv::Mat transform;  // 2 x 3, empty when no fit was found
  std::vector<uchar> inliers;
};

SimilarityFit fitSimilarity(const PatchMatches& buddies, const PatchGeometry& desired, const PatchGeometry& current) {
  SimilarityFit fit;
  fit.inliers.assign(buddies.size(), 0);
  if (buddies.size() < 3) return fit;
  std::vector<cv::Point2f> from, to;
  for (const PatchMatch& m : buddies) {
    const Eigen::Vector2d c = current.pixel(m.current), d = desired.pixel(m.desired);
    from.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    to.emplace_back(static_cast<float>(d.x()), static_cast<float>(d.y()));
  }
  const double patch_px = 0.5 * (desired.scale.x() + desired.scale.y()) * desired.patch_size;
  // OpenCV's RANSAC draws from a fixed seed: the fit is deterministic.
  fit.transform = cv::estimateAffinePartial2D(from, to, fit.inliers, cv::RANSAC, patch_px, 2000, 0.995, 10);
  if (fit.transform.empty()) fit.inliers.assign(buddies.size(), 0);  // OpenCV may leave the mask as it was
  return fit;
}

}  // namespace

const char* alignmentScoreName(AlignmentScore score) {
  switch (score) {
    case AlignmentScore::SelectedPairs: return "selected";
    case AlignmentScore::AllBestBuddies: return "all";
    case AlignmentScore::Consistent: return "consistent";
  }
  return "?";
}

cv::Mat rotateImage(const cv::Mat& image, double angle_deg) {
  if (!std::isfinite(angle_deg)) throw Error("rotateImage: the angle is not finite");
  const double a = wrapDegrees(angle_deg);
  if (a == 0) return image.clone();
  // Centre of the pixel grid, so that a square image maps exactly onto itself by quarter turns. OpenCV's positive
  // angle is counter-clockwise on screen, ours clockwise: hence -a.
  const cv::Point2f centre(static_cast<float>(image.cols - 1) / 2.0f, static_cast<float>(image.rows - 1) / 2.0f);
  const cv::Mat m = cv::getRotationMatrix2D(centre, -a, 1.0);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(255));
  return out;
}

void validate(const RotationAlignmentParams& params) {
  const double n = 360.0 / params.spacing_deg;
  if (!(params.spacing_deg > 0) || params.spacing_deg > 360 || std::abs(n - std::round(n)) > 1e-9)
    throw Error("setting 'align_spacing': 360 must be a whole multiple of it (90, 45, 30, 15, ...), got " +
                std::to_string(params.spacing_deg));
  if (params.k < 1) throw Error("setting 'align_matches' must be at least 1");
}

RotationAlignment alignRotation(Backbone& backbone, const FeatureGrid& desired, cv::Size desired_size,
                                const cv::Mat& current, const RotationAlignmentParams& params, Rng& rng) {
  validate(params);
  const int count = static_cast<int>(std::lround(360.0 / params.spacing_deg));
  std::vector<double> angles;
  std::vector<cv::Mat> rotated;
  for (int i = 0; i < count; ++i) {
    angles.push_back(i * params.spacing_deg);
    rotated.push_back(rotateImage(current, angles.back()));
  }
  const std::vector<FeatureGrid> grids = backbone.extract(rotated, params.input);
  if (grids.size() != rotated.size()) throw Error("alignRotation: the backbone returned a wrong number of grids");

  const int ps = backbone.patchSize();
  const PatchGeometry desired_geometry = PatchGeometry::forInput(
      desired.cols, ps, params.input.width, params.input.height, desired_size.width, desired_size.height);
  RotationAlignment out;
  out.spacing = params.spacing_deg;
  size_t best = 0;
  for (size_t i = 0; i < grids.size(); ++i) {
    const PatchMatches buddies = bestBuddies(patchSimilarity(desired, grids[i], params.binning));
    RotationCandidate c{angles[i], -1.0, static_cast<int>(buddies.size()), angles[i]};
    SimilarityFit fit;
    if (params.score == AlignmentScore::Consistent || params.refine)
      fit = fitSimilarity(buddies, desired_geometry,
                          PatchGeometry::forInput(grids[i].cols, ps, params.input.width, params.input.height,
                                                  current.cols, current.rows));
    if (params.score == AlignmentScore::Consistent) {
      double sum = 0;
      for (size_t j = 0; j < buddies.size(); ++j) sum += fit.inliers[j] ? buddies[j].cosine : 0.0;
      if (!buddies.empty()) c.score = sum / static_cast<double>(desired.rows * desired.cols);
    } else {
      const PatchMatches scored =
          params.score == AlignmentScore::SelectedPairs ? sampleMatches(buddies, params.k, rng) : buddies;
      if (!scored.empty())
        c.score = std::accumulate(scored.begin(), scored.end(), 0.0,
                                  [](double s, const PatchMatch& m) { return s + m.cosine; }) /
                  static_cast<double>(scored.size());
    }
    if (params.refine && !fit.transform.empty()) {
      const double phi = std::atan2(fit.transform.at<double>(1, 0), fit.transform.at<double>(0, 0)) * 180.0 / M_PI;
      if (std::abs(phi) < params.spacing_deg) c.refined = wrapDegrees(angles[i] + phi);
    }
    if (out.candidates.empty() || c.score > out.candidates[best].score) best = i;
    out.candidates.push_back(c);
  }
  // Refinement off: refined == angle. On: the best candidate's angle plus its similarity's rotation.
  out.angle = out.candidates[best].refined;
  out.refinement = std::remainder(out.angle - angles[best], 360.0);
  return out;
}

}  // namespace artvs
