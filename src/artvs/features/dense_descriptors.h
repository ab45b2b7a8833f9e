#pragma once
// Dense patch descriptors and their cosine similarity (METHOD.md section 2): hierarchy-1 log-binning of Amir et al.
// (each patch described by the 3 x 3 neighbourhood of raw tokens, edge-clamped, then L2-normalised).
#include <Eigen/Core>

#include "artvs/core/feature_grid.h"

namespace artvs {

enum class Binning { None, LogHierarchy1 };

// Reference form: rows x cols x 9D descriptors, neighbours row-major from (y-1, x-1) to (y+1, x+1), centre included,
// indices clamped to the grid edge, each descriptor L2-normalised. Kept as the test oracle for the efficient form.
FeatureGrid binDescriptorsNaive(const FeatureGrid& grid);

// Each token divided by its L2 norm (zero tokens stay zero).
FeatureGrid normalizeDescriptors(const FeatureGrid& grid);

// Raw token dot products S(i, j) = <f_i, g_j>, Nd x Nc, one matrix product.
Eigen::MatrixXf tokenDotProducts(const FeatureGrid& desired, const FeatureGrid& current);

// Cosine similarity of the binned descriptors without forming them (METHOD.md section 2, efficient exact form):
// sum over the 9 offsets o of S(clamp(i + o), clamp(j + o)), divided by the binned norms. Nd x Nc.
// Equal to binDescriptorsNaive(desired) . binDescriptorsNaive(current)^T. The grids may differ in size.
Eigen::MatrixXf binnedCosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current);

// Plain cosine similarity of the raw tokens (binning disabled). Nd x Nc.
Eigen::MatrixXf cosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current);

// The similarity the matcher uses for a given binning choice.
Eigen::MatrixXf patchSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Binning binning);

// The matrices one similarity evaluation writes, kept by the caller across iterations: a servo loop at full
// resolution reuses two 145 MB matrices instead of mapping fresh ones every frame (their storage is kept when the
// size is unchanged).
struct SimilarityWorkspace {
  Eigen::MatrixXf similarity;  // the result, Nd x Nc
  Eigen::MatrixXf products;    // raw token products (binned form)
  size_t bytes() const { return sizeof(float) * static_cast<size_t>(similarity.size() + products.size()); }
};

// The same into a caller's matrices.
void tokenDotProducts(const FeatureGrid& desired, const FeatureGrid& current, Eigen::MatrixXf& out);
void binnedCosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Eigen::MatrixXf& out,
                            Eigen::MatrixXf& products);
void cosineSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Eigen::MatrixXf& out);
void patchSimilarity(const FeatureGrid& desired, const FeatureGrid& current, Binning binning,
                     SimilarityWorkspace& workspace);  // result in workspace.similarity

}  // namespace artvs
