#include "artvs/servoing/ibvs.h"

#include <cmath>

#include <Eigen/SVD>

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

Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& A, double relative_tolerance) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  const double cutoff = s.size() ? relative_tolerance * s[0] : 0.0;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(s.size());
  for (Eigen::Index i = 0; i < s.size(); ++i)
    if (s[i] > cutoff) inv[i] = 1.0 / s[i];
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

IbvsController::IbvsController(const CameraIntrinsics& camera, const IbvsParams& params)
    : camera_(camera), params_(params) {}

IbvsOutput IbvsController::update(const Correspondences& matches, const cv::Mat& depth) {
  IbvsOutput out;
  if (depth.empty() || depth.type() != CV_32F) {
    out.reason = "depth map missing or not CV_32F";
    return out;
  }
  // Keep only correspondences with a usable depth at the current point (the reference substitutes Z = 100 m,
  // which silently disables translation; we drop the point instead).
  std::vector<Eigen::Vector4d> pts;  // x, y, x*, y* in normalised coordinates
  std::vector<double> depths;
  pts.reserve(matches.size());
  for (const auto& m : matches) {
    const int u = static_cast<int>(std::lround(m.current.x()));
    const int v = static_cast<int>(std::lround(m.current.y()));
    double z = std::numeric_limits<double>::quiet_NaN();
    if (u >= 0 && v >= 0 && u < depth.cols && v < depth.rows) z = depth.at<float>(v, u);
    const bool finite = std::isfinite(m.current.x()) && std::isfinite(m.current.y()) && std::isfinite(m.desired.x()) &&
                        std::isfinite(m.desired.y());
    if (!finite || !(z >= params_.min_depth && z <= params_.max_depth)) {
      ++out.dropped_depth;
      continue;
    }
    const Eigen::Vector2d s = camera_.normalise(m.current), sd = camera_.normalise(m.desired);
    pts.emplace_back(s.x(), s.y(), sd.x(), sd.y());
    depths.push_back(z);
  }
  out.used = static_cast<int>(pts.size());
  if (out.used < params_.min_points) {
    out.reason = "only " + std::to_string(out.used) + " usable correspondences (" + std::to_string(out.dropped_depth) +
                 " dropped for invalid depth)";
    return out;  // skipped: zero command, smoothing state untouched
  }
  const Eigen::Index k = out.used;
  Eigen::VectorXd x(k), y(k), Z(k), e(2 * k);
  for (Eigen::Index i = 0; i < k; ++i) {
    const auto& p = pts[static_cast<size_t>(i)];
    x[i] = p[0];
    y[i] = p[1];
    Z[i] = depths[static_cast<size_t>(i)];
    e[2 * i] = p[0] - p[2];  // e = s - s*
    e[2 * i + 1] = p[1] - p[3];
  }
  const Eigen::MatrixXd L = interactionMatrix(x, y, Z);
  out.raw = -params_.gain * pseudoInverse(L, params_.pinv_tolerance) * e;
  // EMA with alpha weighting the new value; the first call of a run takes the raw value.
  ema_ = has_ema_ ? Twist(params_.ema_alpha * out.raw + (1.0 - params_.ema_alpha) * ema_) : out.raw;
  has_ema_ = true;
  out.command = ema_.cwiseMax(-params_.clip).cwiseMin(params_.clip);
  out.valid = true;
  return out;
}

}  // namespace artvs
