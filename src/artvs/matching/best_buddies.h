#pragma once
// Best-buddy matching (paper eq. 3, METHOD.md section 3): mutual nearest neighbours by cosine similarity, seeded
// uniform subsampling, and the mapping from patch indices to original-image pixels.
#include <vector>

#include <Eigen/Core>

#include "artvs/core/correspondence.h"
#include "artvs/core/random.h"

namespace artvs {

// One mutual nearest neighbour: flat patch indices (row * cols + col) in the desired and current grids.
struct PatchMatch {
  int desired = 0, current = 0;
  float cosine = 0;
};

using PatchMatches = std::vector<PatchMatch>;

// (i, j) kept iff j = argmax_k sim(i, k) and i = argmax_l sim(l, j); no ratio test, no threshold. Ties go to the
// lowest index (as argmax does). Ordered by desired index.
PatchMatches bestBuddies(const Eigen::MatrixXf& similarity);
// ROI mode (METHOD.md section 7): the same with the desired patches whose `keep` entry is false (background of the
// target mask) taken out of the competition, so they neither match nor block a target patch's buddy. Their rows of
// `similarity` are overwritten. `keep` has one entry per desired patch; empty keeps all.
PatchMatches bestBuddies(Eigen::MatrixXf& similarity, const std::vector<bool>& keep);

// k matches drawn uniformly without replacement, in draw order (all of them, shuffled, when k >= size).
PatchMatches sampleMatches(const PatchMatches& matches, int k, Rng& rng);

// Where the patches of one grid lie in the original image: patch (r, c) has its centre at
// ((c + 0.5) ps, (r + 0.5) ps) in the network input, shifted by `offset` (a tile's place on the tiling canvas, in
// input pixels), then scaled to the original image by `scale` = (W / input W, H / input H).
struct PatchGeometry {
  int cols = 0;
  int patch_size = 0;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  Eigen::Vector2d scale = Eigen::Vector2d::Ones();

  // A grid of `cols` patches fed at `input_width` x `input_height` from a `width` x `height` original.
  static PatchGeometry forInput(int cols, int patch_size, int input_width, int input_height, int width, int height);
  // Sub-pixel centre of patch `index` in the original image.
  Eigen::Vector2d pixel(int index) const;
};

// Matches as pixel correspondences (score = cosine, tile = `tile`).
Correspondences toCorrespondences(const PatchMatches& matches, const PatchGeometry& desired,
                                  const PatchGeometry& current, int tile = -1);

}  // namespace artvs
