#include "artvs/core/correspondence.h"

namespace artvs {

double meanPixelError(const Correspondences& c) {
  if (c.empty()) return 0.0;
  double sum = 0;
  for (const auto& m : c) sum += (m.current - m.desired).norm();
  return sum / static_cast<double>(c.size());
}

}  // namespace artvs
