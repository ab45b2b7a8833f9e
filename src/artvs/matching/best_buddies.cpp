#include "artvs/matching/best_buddies.h"

#include <omp.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "artvs/core/error.h"

namespace artvs {

PatchMatches bestBuddies(const Eigen::MatrixXf& similarity) {
  const Eigen::Index nd = similarity.rows(), nc = similarity.cols();
  if (nd == 0 || nc == 0) return {};
  // One pass over the column-major matrix gives both argmaxes: per column directly, per row by running maxima.
  // Large matrices (the full-resolution pass: 6030 x 6030) split the columns into one contiguous range per thread;
  // the ranges' row maxima are then merged in column order, so ties resolve exactly as in one pass.
  const int parts = nd * nc >= (Eigen::Index{1} << 20) ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<Eigen::VectorXf> part_best(static_cast<size_t>(parts));
  std::vector<Eigen::VectorXi> part_arg(static_cast<size_t>(parts));
  Eigen::VectorXi col_arg(nc);
#pragma omp parallel for schedule(static, 1) num_threads(parts) if (parts > 1)
  for (int p = 0; p < parts; ++p) {
    const Eigen::Index j0 = nc * p / parts, j1 = nc * (p + 1) / parts;
    Eigen::VectorXf& row_best = part_best[static_cast<size_t>(p)];
    Eigen::VectorXi& row_arg = part_arg[static_cast<size_t>(p)];
    if (j0 == j1) continue;
    row_best = similarity.col(j0);
    row_arg = Eigen::VectorXi::Constant(nd, static_cast<int>(j0));
    for (Eigen::Index j = j0; j < j1; ++j) {
      Eigen::Index i_best = 0;
      similarity.col(j).maxCoeff(&i_best);  // first maximum: lowest index on ties
      col_arg(j) = static_cast<int>(i_best);
      if (j == j0) continue;
      // Strictly greater: the lowest column wins ties.
      const auto better = similarity.col(j).array() > row_best.array();
      row_arg = better.select(static_cast<int>(j), row_arg);
      row_best = better.select(similarity.col(j), row_best);
    }
  }
  Eigen::VectorXf row_best = std::move(part_best[0]);
  Eigen::VectorXi row_arg = std::move(part_arg[0]);
  for (size_t p = 1; p < part_best.size(); ++p) {
    if (part_best[p].size() == 0) continue;
    const auto better = part_best[p].array() > row_best.array();
    row_arg = better.select(part_arg[p], row_arg);
    row_best = better.select(part_best[p], row_best);
  }
  PatchMatches out;
  for (Eigen::Index i = 0; i < nd; ++i) {
    const int j = row_arg(i);
    if (col_arg(j) == i) out.push_back({static_cast<int>(i), j, similarity(i, j)});
  }
  return out;
}

PatchMatches bestBuddies(Eigen::MatrixXf& similarity, const std::vector<bool>& keep) {
  if (keep.empty()) return bestBuddies(similarity);
  if (keep.size() != static_cast<size_t>(similarity.rows()))
    throw Error("best buddies: the patch mask has " + std::to_string(keep.size()) + " entries for " +
                std::to_string(similarity.rows()) + " desired patches");
  // Below every cosine: a suppressed row is nobody's column maximum while one kept row exists.
  constexpr float kSuppressed = -4.0f;
  for (Eigen::Index i = 0; i < similarity.rows(); ++i)
    if (!keep[static_cast<size_t>(i)]) similarity.row(i).setConstant(kSuppressed);
  PatchMatches out = bestBuddies(static_cast<const Eigen::MatrixXf&>(similarity));
  std::erase_if(out, [&](const PatchMatch& m) { return !keep[static_cast<size_t>(m.desired)]; });
  return out;
}

PatchMatches sampleMatches(const PatchMatches& matches, int k, Rng& rng) {
  PatchMatches out;
  for (const int idx : rng.sampleWithoutReplacement(static_cast<int>(matches.size()), k))
    out.push_back(matches[static_cast<size_t>(idx)]);
  return out;
}

PatchGeometry PatchGeometry::forInput(int cols, int patch_size, int input_width, int input_height, int width,
                                      int height) {
  PatchGeometry g;
  g.cols = cols;
  g.patch_size = patch_size;
  g.scale = {static_cast<double>(width) / input_width, static_cast<double>(height) / input_height};
  return g;
}

Eigen::Vector2d PatchGeometry::pixel(int index) const {
  const int r = index / cols, c = index % cols;
  const Eigen::Vector2d input((c + 0.5) * patch_size + offset.x(), (r + 0.5) * patch_size + offset.y());
  return input.cwiseProduct(scale);
}

Correspondences toCorrespondences(const PatchMatches& matches, const PatchGeometry& desired,
                                  const PatchGeometry& current, int tile) {
  Correspondences out;
  out.reserve(matches.size());
  for (const PatchMatch& m : matches) {
    Correspondence c;
    c.desired = desired.pixel(m.desired);
    c.current = current.pixel(m.current);
    c.score = m.cosine;
    c.tile = tile;
    out.push_back(c);
  }
  return out;
}

}  // namespace artvs
