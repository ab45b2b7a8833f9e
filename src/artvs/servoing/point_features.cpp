#include "artvs/servoing/point_features.h"

#include <cmath>
#include <limits>

namespace artvs {

PointFeatures pointFeatures(const Correspondences& matches, const cv::Mat& depth, const CameraIntrinsics& camera,
                            double min_depth, double max_depth) {
  PointFeatures f;
  const Eigen::Index n = static_cast<Eigen::Index>(matches.size());
  for (Eigen::VectorXd* v : {&f.x, &f.y, &f.xd, &f.yd, &f.Z}) v->resize(n);
  const bool have_depth = !depth.empty() && depth.type() == CV_32F;
  Eigen::Index k = 0;
  for (size_t i = 0; i < matches.size(); ++i) {
    const Correspondence& m = matches[i];
    const bool finite = std::isfinite(m.current.x()) && std::isfinite(m.current.y()) && std::isfinite(m.desired.x()) &&
                        std::isfinite(m.desired.y());
    double z = std::numeric_limits<double>::quiet_NaN();
    if (finite && have_depth) {
      const long u = std::lround(m.current.x()), v = std::lround(m.current.y());
      if (u >= 0 && v >= 0 && u < depth.cols && v < depth.rows)
        z = depth.at<float>(static_cast<int>(v), static_cast<int>(u));
    }
    // The reference substitutes Z = 100 m for a missing depth, which silently disables translation; we drop it.
    if (!(z >= min_depth && z <= max_depth)) {
      ++f.dropped_depth;
      continue;
    }
    const Eigen::Vector2d s = camera.normalise(m.current), sd = camera.normalise(m.desired);
    f.x[k] = s.x(), f.y[k] = s.y(), f.xd[k] = sd.x(), f.yd[k] = sd.y(), f.Z[k] = z;
    f.match_index.push_back(static_cast<int>(i));
    ++k;
  }
  for (Eigen::VectorXd* v : {&f.x, &f.y, &f.xd, &f.yd, &f.Z}) v->conservativeResize(k);
  return f;
}

}  // namespace artvs
