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
  if (params.rescore < 0) throw Error("setting 'align_rescore' must be 0 (off) or positive");
  if (params.rescore > 0 && !params.refine) throw Error("setting 'align_rescore' needs 'align_refine': true");
}

namespace {

// One rotated view's score (and, refinement on, its similarity's rotation in degrees; 0 when none fits or it is not
// smaller than the spacing).
struct ViewScore {
  double score = -1;
  int buddies = 0;
  double rotation = 0;
};

ViewScore scoreView(const FeatureGrid& desired, const PatchGeometry& desired_geometry, const FeatureGrid& view,
                    cv::Size current_size, int patch_size, const RotationAlignmentParams& params, Rng& rng) {
  const PatchMatches buddies = bestBuddies(patchSimilarity(desired, view, params.binning));
  ViewScore out;
  out.buddies = static_cast<int>(buddies.size());
  SimilarityFit fit;
  if (params.score == AlignmentScore::Consistent || params.refine)
    fit = fitSimilarity(buddies, desired_geometry,
                        PatchGeometry::forInput(view.cols, patch_size, params.input.width, params.input.height,
                                                current_size.width, current_size.height));
  if (params.score == AlignmentScore::Consistent) {
    double sum = 0;
    for (size_t j = 0; j < buddies.size(); ++j) sum += fit.inliers[j] ? buddies[j].cosine : 0.0;
    if (!buddies.empty()) out.score = sum / static_cast<double>(desired.rows * desired.cols);
  } else {
    const PatchMatches scored =
        params.score == AlignmentScore::SelectedPairs ? sampleMatches(buddies, params.k, rng) : buddies;
    if (!scored.empty())
      out.score = std::accumulate(scored.begin(), scored.end(), 0.0,
                                  [](double s, const PatchMatch& m) { return s + m.cosine; }) /
                  static_cast<double>(scored.size());
  }
  if (params.refine && !fit.transform.empty()) {
    const double phi = std::atan2(fit.transform.at<double>(1, 0), fit.transform.at<double>(0, 0)) * 180.0 / M_PI;
    if (std::abs(phi) < params.spacing_deg) out.rotation = phi;
  }
  return out;
}

}  // namespace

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
    const ViewScore v = scoreView(desired, desired_geometry, grids[i], current.size(), ps, params, rng);
    out.candidates.push_back({angles[i], v.score, v.buddies, wrapDegrees(angles[i] + v.rotation)});
    if (v.score > out.candidates[best].score) best = i;
  }
  // Refinement off: refined == angle. On: the best candidate's angle plus its similarity's rotation.
  out.angle = out.candidates[best].refined;
  out.refinement = std::remainder(out.angle - angles[best], 360.0);
  if (params.rescore <= 0) return out;

  // Rescoring: the best `rescore` candidates at their refined angles, against every candidate at its own angle.
  std::vector<size_t> order(out.candidates.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return out.candidates[a].score > out.candidates[b].score; });
  order.resize(std::min(order.size(), static_cast<size_t>(params.rescore)));
  std::vector<size_t> moved;  // the rescored candidates whose refinement moved them; the others keep their score
  std::vector<cv::Mat> views;
  for (size_t i : order) {
    RotationCandidate& c = out.candidates[i];
    if (c.score < 0) continue;
    if (c.refined == c.angle) {
      c.refined_score = c.score;
    } else {
      moved.push_back(i);
      views.push_back(rotateImage(current, c.refined));
    }
  }
  if (!views.empty()) {
    const std::vector<FeatureGrid> again = backbone.extract(views, params.input);
    if (again.size() != views.size()) throw Error("alignRotation: the backbone returned a wrong number of grids");
    Rng draws = rng;  // the sampled score draws from a copy: the trial's own stream goes on as without rescoring
    for (size_t j = 0; j < moved.size(); ++j)
      out.candidates[moved[j]].refined_score =
          scoreView(desired, desired_geometry, again[j], current.size(), ps, params, draws).score;
  }
  double best_score = out.candidates[best].refined_score;  // the refined best candidate unless something beats it
  for (size_t i = 0; i < out.candidates.size(); ++i) {
    const RotationCandidate& c = out.candidates[i];
    if (c.refined_score > best_score) {
      best_score = c.refined_score;
      out.angle = c.refined;
      out.refinement = std::remainder(c.refined - c.angle, 360.0);
    }
    if (c.score > best_score) {
      best_score = c.score;
      out.angle = c.angle;
      out.refinement = 0;
    }
  }
  return out;
}

}  // namespace artvs
