#pragma once
// OURS, an option of the ViT methods (`match_filter`): best buddies are mutual nearest neighbours by appearance
// only, and on perturbed views (erased areas, noise, wrapped colours) many of them are wrong. Keeping the ones that
// agree on one homography between the two images (RANSAC) removes them before the K pairs are drawn. A homography
// holds exactly for a planar target (the benchmark's poster, a table top) and approximately for a scene far from
// the camera; the tolerance is generous (patch-sized), so moderate relief passes.
#include <vector>

#include "artvs/core/correspondence.h"

namespace artvs {

enum class MatchFilter { None, Homography };

const char* matchFilterName(MatchFilter filter);  // "none", "homography"

// One flag per correspondence: true when it lies within `tolerance_px` (reprojection in the desired image) of the
// RANSAC homography. With fewer than 8 correspondences, or when no homography is found, every flag is true: the
// filter then leaves the reference behaviour unchanged instead of emptying the set. Deterministic (OpenCV's
// RANSAC draws from a fixed seed).
std::vector<bool> homographyInliers(const Correspondences& matches, double tolerance_px);

}  // namespace artvs
