#pragma once
// Tiled refinement (paper eq. 5 and section "Tiled Refinement Phase", METHOD.md section 5): the n x n tile grid,
// cutting images into tiles, tile-local best buddies with a per-tile quota, pooled top-K, coordinate recovery.
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"
#include "artvs/core/feature_grid.h"
#include "artvs/core/random.h"
#include "artvs/features/dense_descriptors.h"
#include "artvs/matching/best_buddies.h"

namespace artvs {

// cols x rows tiles of tile_size x tile_size pixels on a (cols S) x (rows S) canvas that maps back to `image`.
struct TileGrid {
  int cols = 1, rows = 1;
  int tile_size = 0;
  cv::Size image;  // original W x H

  int count() const { return cols * rows; }
  cv::Size canvas() const { return {cols * tile_size, rows * tile_size}; }
  // Tile t (row-major) on the canvas.
  cv::Rect tileRect(int t) const;
  // The tile that holds pixel (u, v) of the original image (clamped to the grid), or -1 for a non-finite point.
  int tileAt(double u, double v) const;
  // Patch centres of tile t in original pixels: tile-local centre + (col S, row S), rescaled from canvas to W x H.
  PatchGeometry patchGeometry(int t, int patch_size) const;
};

// Paper eq. 5: n = max(ceil(W / S), ceil(H / S)); 6 for S = 256 and 1440 x 1080, 7 for S = 224.
int tileGridSide(cv::Size image, int tile_size);
// n x n grid from eq. 5, or side_override x side_override when side_override > 0.
TileGrid squareTileGrid(cv::Size image, int tile_size, int side_override = 0);
// ROI mode: n_w = ceil(W_roi / S), n_h = ceil(H_roi / S) (at least 1 each); maps back to the ROI's own size.
TileGrid roiTileGrid(cv::Size roi, int tile_size);

// The image resized to the grid's canvas and cut into count() tiles of S x S, row-major.
std::vector<cv::Mat> cutTiles(const cv::Mat& image, const TileGrid& grid);

// Per-tile quota K_t = max(4, floor(K / tiles)) (the ROI mode's is roiGrid's max(1, floor(K / tiles))).
int tileQuota(int k, int tiles);

struct TiledPatchMatch {
  int tile = 0;
  PatchMatch match;
};

// Each tile's best buddies subsampled to at most tileQuota(k, tiles) (uniformly, without replacement), pooled, and
// the k with the highest cosine kept, best first (stable: equal cosines keep tile order). quota > 0 replaces
// tileQuota (the ROI mode). per_tile_streams: each tile samples from its own stream (one draw of `rng`, then
// Rng::forStream per tile), so that a tile's sample does not depend on which other tiles were matched (tile
// scheduling); off: one stream through the tiles in order (the paper presets, every older record).
std::vector<TiledPatchMatch> selectTiledMatches(const std::vector<PatchMatches>& per_tile, int k, Rng& rng,
                                                int quota = 0, bool per_tile_streams = false);

struct TiledMatching {
  Correspondences matches;  // at most k, best first, Correspondence::tile set
  int candidates = 0;       // best buddies over all tiles before sampling
};

// The ROI mode's additions to tiled matching (METHOD.md section 7).
struct TileMatchOptions {
  int quota = 0;  // per-tile K_t; 0: tileQuota
  // Per tile, one entry per desired patch: false suppresses it (the target mask's background); empty: keep all.
  std::vector<std::vector<bool>> desired_keep;
  // Tile scheduling (tile_schedule.h): only the tiles marked here are matched, the others' feature grids are not
  // read (they may be empty), and every tile samples from its own stream; empty: every tile, one stream.
  std::vector<bool> active;
};

// Desired tile t matched only against current tile t (binning inside each tile), then selectTiledMatches and
// coordinate recovery. The grids' `image` sizes are the originals the two canvases map back to.
TiledMatching matchTiles(const std::vector<FeatureGrid>& desired, const std::vector<FeatureGrid>& current,
                         const TileGrid& desired_grid, const TileGrid& current_grid, int patch_size, int k,
                         Binning binning, Rng& rng, const TileMatchOptions& options = {});

}  // namespace artvs
