#include "artvs/matching/tiling.h"

#include "artvs/core/image_resize.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {
namespace {

int ceilDiv(int a, int b) { return (a + b - 1) / b; }

void checkTileSize(int tile_size) {
  if (tile_size <= 0) throw Error("tiling: tile size must be positive");
}

}  // namespace

cv::Rect TileGrid::tileRect(int t) const {
  return {(t % cols) * tile_size, (t / cols) * tile_size, tile_size, tile_size};
}

int TileGrid::tileAt(double u, double v) const {
  if (!std::isfinite(u) || !std::isfinite(v) || image.width <= 0 || image.height <= 0 || tile_size <= 0) return -1;
  const auto cell = [this](double x, int extent, int canvas_extent, int cells) {
    // Clamped as a double: a far-off point must not overflow the conversion to int.
    const double c = std::floor(x * canvas_extent / extent / tile_size);
    return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(cells - 1)));
  };
  return cell(v, image.height, canvas().height, rows) * cols + cell(u, image.width, canvas().width, cols);
}

PatchGeometry TileGrid::patchGeometry(int t, int patch_size) const {
  const cv::Rect r = tileRect(t);
  PatchGeometry g = PatchGeometry::forInput(tile_size / patch_size, patch_size, canvas().width, canvas().height,
                                            image.width, image.height);
  g.offset = {r.x, r.y};
  return g;
}

int tileGridSide(cv::Size image, int tile_size) {
  checkTileSize(tile_size);
  return std::max({ceilDiv(image.width, tile_size), ceilDiv(image.height, tile_size), 1});
}

TileGrid squareTileGrid(cv::Size image, int tile_size, int side_override) {
  const int n = side_override > 0 ? side_override : tileGridSide(image, tile_size);
  return {n, n, tile_size, image};
}

TileGrid roiTileGrid(cv::Size roi, int tile_size) {
  checkTileSize(tile_size);
  return {std::max(1, ceilDiv(roi.width, tile_size)), std::max(1, ceilDiv(roi.height, tile_size)), tile_size, roi};
}

std::vector<cv::Mat> cutTiles(const cv::Mat& image, const TileGrid& grid) {
  const cv::Mat canvas = resizeAntialiased(image, grid.canvas());
  std::vector<cv::Mat> tiles;
  tiles.reserve(static_cast<size_t>(grid.count()));
  for (int t = 0; t < grid.count(); ++t) tiles.push_back(canvas(grid.tileRect(t)).clone());
  return tiles;
}

int tileQuota(int k, int tiles) { return std::max(4, tiles > 0 ? k / tiles : k); }

std::vector<TiledPatchMatch> selectTiledMatches(const std::vector<PatchMatches>& per_tile, int k, Rng& rng, int quota,
                                                bool per_tile_streams) {
  if (quota <= 0) quota = tileQuota(k, static_cast<int>(per_tile.size()));
  std::vector<TiledPatchMatch> pool;
  const uint64_t base = per_tile_streams ? rng.next() : 0;
  for (size_t t = 0; t < per_tile.size(); ++t) {
    if (per_tile[t].empty()) continue;  // an unscheduled tile, or one without best buddies: nothing to draw
    std::optional<Rng> own;
    if (per_tile_streams) own.emplace(Rng::forStream(base, t));
    for (const PatchMatch& m : sampleMatches(per_tile[t], quota, own ? *own : rng))
      pool.push_back({static_cast<int>(t), m});
  }
  std::stable_sort(pool.begin(), pool.end(),
                   [](const TiledPatchMatch& a, const TiledPatchMatch& b) { return a.match.cosine > b.match.cosine; });
  if (pool.size() > static_cast<size_t>(std::max(k, 0))) pool.resize(static_cast<size_t>(std::max(k, 0)));
  return pool;
}

TiledMatching matchTiles(const std::vector<FeatureGrid>& desired, const std::vector<FeatureGrid>& current,
                         const TileGrid& desired_grid, const TileGrid& current_grid, int patch_size, int k,
                         Binning binning, Rng& rng, const TileMatchOptions& options) {
  const size_t n = static_cast<size_t>(current_grid.count());
  if (desired.size() != n || current.size() != n || desired_grid.count() != current_grid.count())
    throw Error("tiling: desired and current tile counts differ from the grid");
  TiledMatching out;
  std::vector<PatchMatches> per_tile(n);
  const int side = current_grid.tile_size / patch_size;
  if (!options.active.empty() && options.active.size() != n)
    throw Error("tiling: the tile schedule does not match the tile count");
  const auto active = [&](size_t t) { return options.active.empty() || options.active[t]; };
  for (size_t t = 0; t < n; ++t)
    if (active(t) &&
        (desired[t].cols != side || current[t].cols != side || desired[t].rows != side || current[t].rows != side))
      throw Error("tiling: a tile's feature grid is not (S / patch size) patches square");
  if (!options.desired_keep.empty() && options.desired_keep.size() != n)
    throw Error("tiling: the patch masks do not match the tile count");
  const std::vector<bool> keep_all;
  // Tiles are independent (each matches only its counterpart): one per thread at a time.
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < n; ++t) {
    if (!active(t)) continue;
    Eigen::MatrixXf similarity = patchSimilarity(desired[t], current[t], binning);
    per_tile[t] = bestBuddies(similarity, options.desired_keep.empty() ? keep_all : options.desired_keep[t]);
  }
  for (const PatchMatches& m : per_tile) out.candidates += static_cast<int>(m.size());
  for (const TiledPatchMatch& m : selectTiledMatches(per_tile, k, rng, options.quota, !options.active.empty())) {
    const auto c = toCorrespondences({m.match}, desired_grid.patchGeometry(m.tile, patch_size),
                                     current_grid.patchGeometry(m.tile, patch_size), m.tile);
    out.matches.push_back(c.front());
  }
  return out;
}

}  // namespace artvs
