#pragma once
// The IBVS control law shared by every method (paper eq. 1-2, METHOD.md section 6): interaction matrix at the
// current points and depths, SVD pseudo-inverse, gain, exponential smoothing and per-component clipping; optionally
// M-estimator weights on the points (statistically robust IBVS, Comport, Marchand & Chaumette 2006).
#include <vector>

#include <string>

#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"
#include "artvs/core/types.h"
#include "artvs/servoing/point_features.h"

namespace artvs {

// What the robust law's weights are computed on (IbvsParams::robust_residual).
enum class RobustResidual {
  Error,  // the points' error norms, centred on their median: ViSP's robust servoing (Comport et al. 2006)
  Model,  // the residuals of the errors' least-squares fit by the interaction model, reweighted a few times
};
const char* robustResidualName(RobustResidual residual);         // "error", "model"
RobustResidual robustResidualFromName(const std::string& name);  // throws Error naming both

struct IbvsParams {
  double gain = 0.2;        // lambda: 0.2 in simulation, 0.1 on the robot
  double ema_alpha = 0.8;   // weight of the NEW velocity: v_ema = a v + (1 - a) v_ema_prev
  double clip = 1.0;        // per-component limit of the published command (m/s, rad/s)
  double min_depth = 1e-3;  // depths outside [min_depth, max_depth] (and NaN) drop their correspondence
  double max_depth = 50.0;
  int min_points = 4;            // fewer valid points: skip the iteration, publish zero
  double pinv_tolerance = 1e-6;  // singular values below tolerance * largest are treated as zero
  // Robust law: v = -lambda (W L)+ W e with Tukey weights of the points' error norms (tukeyWeights), so a few wrong
  // correspondences lose their pull instead of biasing the pose (off: the paper's plain law).
  bool robust = false;
  double robust_min_sigma_px = 0.5;  // the weights' scale never drops below this (pixels): noise is not an outlier
  // Error: a right point whose error is far from the median's loses its weight, which is common far from the goal
  // (a roll or a scale change moves the image's edges much more than its centre). Model: a point is an outlier
  // when it disagrees with the one camera motion that explains the others (iteratively reweighted least squares
  // of e = L xi, robust_iterations fits), whatever its error's size. A consensus of a 6-DOF motion needs many
  // more points than 6: with fewer than robust_model_min_points the fit follows any few of them (measured: a
  // dozen wrong coarse matches drove the camera away), and the error norms are used instead.
  RobustResidual robust_residual = RobustResidual::Error;
  int robust_iterations = 3;
  int robust_model_min_points = 18;  // 3 per degree of freedom
};

// Tukey biweight of each residual, as ViSP's vpRobust::MEstimator(TUKEY): centred on the median, scale sigma =
// 1.4826 x the median absolute deviation (at least min_sigma), w = (1 - (r / 4.6851 sigma)^2)^2, 0 beyond.
std::vector<double> tukeyWeights(const std::vector<double>& residuals, double min_sigma);

// Interaction matrix (2K x 6) of K normalised points x, y at depths Z (current-point depth).
Eigen::MatrixXd interactionMatrix(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& Z);

// Moore-Penrose pseudo-inverse by SVD with a relative singular-value tolerance; `rank` and `singular_values`
// (descending) receive what the SVD found when given.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double relative_tolerance, int* rank = nullptr,
                              Eigen::VectorXd* singular_values = nullptr);

struct IbvsOutput {
  Twist raw = Twist::Zero();      // -lambda L+ e before smoothing
  Twist command = Twist::Zero();  // smoothed and clipped: what is sent to the robot
  int used = 0;                   // correspondences that entered the law
  int dropped_depth = 0;          // correspondences dropped for invalid depth
  // The task's conditioning (as vpServo::getTaskRank / getTaskSingularValues): rank of the 2K x 6 interaction
  // matrix at the pseudo-inverse tolerance, and its smallest singular value (near 0: a degenerate point layout).
  int rank = 0;
  double smallest_singular_value = 0;
  int outliers = 0;    // robust law: points of zero weight
  bool valid = false;  // false: iteration skipped, command is zero
  std::string reason;  // why it was skipped
};

// Stateful only through the exponential moving average; one controller per run.
class IbvsController {
 public:
  IbvsController(const CameraIntrinsics& camera, const IbvsParams& params = {});
  // Velocity from correspondences in pixels and the current depth map (CV_32F metres, current-image size).
  IbvsOutput update(const Correspondences& matches, const cv::Mat& depth);
  // The same from features already built (pointFeatures with this controller's camera and depth range).
  IbvsOutput update(const PointFeatures& features);
  PointFeatures features(const Correspondences& matches, const cv::Mat& depth) const {
    return pointFeatures(matches, depth, camera_, params_.min_depth, params_.max_depth);
  }
  void reset() {
    has_ema_ = false;
    ema_.setZero();
  }
  const IbvsParams& params() const { return params_; }

 private:
  CameraIntrinsics camera_;
  IbvsParams params_;
  bool has_ema_ = false;
  Twist ema_ = Twist::Zero();
};

}  // namespace artvs
