#pragma once
// A point correspondence between the current and the desired image, in original-image pixels. Every method (ViT or
// classical) produces these; the IBVS law consumes them.
#include <vector>

#include <Eigen/Core>

namespace artvs {

struct Correspondence {
  Eigen::Vector2d current;  // (u, v) in the current image
  Eigen::Vector2d desired;  // (u, v) in the desired image
  double score = 0;         // cosine similarity (ViT) or negative descriptor distance (classical): higher is better
  int tile = -1;            // tile index in the tiled phase, -1 otherwise
};

using Correspondences = std::vector<Correspondence>;

// Mean pixel distance between current and desired points (the paper's e-bar); 0 for an empty set.
double meanPixelError(const Correspondences& c);

}  // namespace artvs
