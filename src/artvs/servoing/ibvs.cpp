#include "artvs/servoing/ibvs.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "artvs/core/error.h"

namespace artvs {

Eigen::MatrixXd interactionMatrix(const Eigen::VectorXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& Z) {
  const Eigen::Index k = x.size();
  Eigen::MatrixXd L(2 * k, 6);
  for (Eigen::Index i = 0; i < k; ++i) {
    const double xi = x[i], yi = y[i], iz = 1.0 / Z[i];
    // Point-feature interaction matrix (Chaumette & Hutchinson 2006), METHOD.md section 6.
    L.row(2 * i) << -iz, 0, xi * iz, xi * yi, -(1 + xi * xi), yi;
    L.row(2 * i + 1) << 0, -iz, yi * iz, 1 + yi * yi, -xi * yi, -xi;
  }
  return L;
}

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double relative_tolerance, int* rank,
                              Eigen::VectorXd* singular_values) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double cutoff = s.size() ? relative_tolerance * s[0] : 0.0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
  int r = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s[i] > cutoff) inv[i] = 1.0 / s[i], ++r;
  if (rank) *rank = r;
  if (singular_values) *singular_values = s;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

namespace {

double median(std::vector<double> v) {  // the lower median for an even count, as ViSP's vpRobust selects it
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>((v.size() - 1) / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Pixel norm of each point's 2-vector in `v` (normalised coordinates, rows 2i and 2i+1).
std::vector<double> pointNorms(const Eigen::VectorXd& v, const CameraIntrinsics& camera) {
  std::vector<double> norms(static_cast<size_t>(v.size() / 2));
  for (size_t i = 0; i < norms.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(2 * i);
    norms[i] = std::hypot(v[r] * camera.fx, v[r + 1] * camera.fy);
  }
  return norms;
}

template <typename Rows>
Rows pointWeighted(Rows m, const std::vector<double>& w) {  // both rows of point i times w_i
  for (size_t i = 0; i < w.size(); ++i) m.middleRows(static_cast<Eigen::Index>(2 * i), 2) *= w[i];
  return m;
}

}  // namespace

const char* robustResidualName(RobustResidual residual) {
  return residual == RobustResidual::Model ? "model" : "error";
}

RobustResidual robustResidualFromName(const std::string& name) {
  if (name == "error") return RobustResidual::Error;
  if (name == "model") return RobustResidual::Model;
  throw Error("robust_residual must be error or model, not '" + name + "'");
}

std::vector<double> tukeyWeights(const std::vector<double>& residuals, double min_sigma) {
  if (residuals.empty()) return {};
  const double med = median(residuals);
  std::vector<double> deviation(residuals.size());
  for (size_t i = 0; i < residuals.size(); ++i) deviation[i] = std::abs(residuals[i] - med);
  const double sigma = std::max(1.4826 * median(deviation), min_sigma);
  std::vector<double> w(residuals.size(), 0.0);
  for (size_t i = 0; i < residuals.size(); ++i) {
    const double u = deviation[i] / (4.6851 * sigma);
    if (u <= 1) w[i] = (1 - u * u) * (1 - u * u);
  }
  return w;
}

IbvsController::IbvsController(const CameraIntrinsics& camera, const IbvsParams& params)
    : camera_(camera), params_(params) {}

IbvsOutput IbvsController::update(const Correspondences& matches, const cv::Mat& depth) {
  if (depth.empty() || depth.type() != CV_32F) {
    IbvsOutput out;
    out.dropped_depth = static_cast<int>(matches.size());
    out.reason = "depth map missing or not CV_32F";
    return out;
  }
  return update(features(matches, depth));
}

IbvsOutput IbvsController::update(const PointFeatures& f) {
  IbvsOutput out;
  out.used = f.size();
  out.dropped_depth = f.dropped_depth;
  if (out.used < params_.min_points) {
    out.reason = "only " + std::to_string(out.used) + " usable correspondences (" + std::to_string(out.dropped_depth) +
                 " dropped for invalid depth)";
    return out;  // skipped: zero command, smoothing state untouched
  }
  const Eigen::Index k = out.used;
  Eigen::VectorXd e(2 * k);  // e = s - s*
  for (Eigen::Index i = 0; i < k; ++i) {
    e[2 * i] = f.x[i] - f.xd[i];
    e[2 * i + 1] = f.y[i] - f.yd[i];
  }
  Eigen::MatrixXd L = interactionMatrix(f.x, f.y, f.Z);
  if (params_.robust) {
    // One weight per point (both of its rows carry it).
    std::vector<double> w;
    if (params_.robust_residual == RobustResidual::Error || k < params_.robust_model_min_points) {
      w = tukeyWeights(pointNorms(e, camera_), params_.robust_min_sigma_px);
    } else {
      w.assign(static_cast<size_t>(k), 1.0);
      for (int fit = 0; fit < std::max(1, params_.robust_iterations); ++fit) {
        const Eigen::VectorXd xi = pseudoInverse(pointWeighted(L, w), params_.pinv_tolerance) * pointWeighted(e, w);
        w = tukeyWeights(pointNorms(e - L * xi, camera_), params_.robust_min_sigma_px);
      }
    }
    for (const double wi : w) out.outliers += wi == 0 ? 1 : 0;
    L = pointWeighted(std::move(L), w);
    e = pointWeighted(std::move(e), w);
  }
  Eigen::VectorXd singular_values;
  out.raw = -params_.gain * pseudoInverse(L, params_.pinv_tolerance, &out.rank, &singular_values) * e;
  out.smallest_singular_value = singular_values.size() ? singular_values[singular_values.size() - 1] : 0.0;
  // EMA with alpha weighting the new value; the first call of a run takes the raw value.
  ema_ = has_ema_ ? Twist(params_.ema_alpha * out.raw + (1.0 - params_.ema_alpha) * ema_) : out.raw;
  has_ema_ = true;
  out.command = ema_.cwiseMax(-params_.clip).cwiseMin(params_.clip);
  out.valid = true;
  return out;
}

}  // namespace artvs
