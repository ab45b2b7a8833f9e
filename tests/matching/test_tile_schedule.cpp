// Tile scheduling: a pass over a schedule that holds every tile that fed the all-tiles pass keeps the same matches;
// the scheduler computes the feeders plus a rotating share, and a full pass when the kept set degrades.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "artvs/core/error.h"
#include "artvs/core/random.h"
#include "artvs/matching/tile_schedule.h"
#include "artvs/matching/tiling.h"

namespace artvs {
namespace {

constexpr int kSide = 6, kPatches = 8, kDim = 16;  // 6 x 6 tiles of 8 x 8 patches (tile 128 px, patch 16 px)

// Desired tiles of random descriptors; the current tile t is its desired tile plus noise that grows with t, so
// that tiles differ in how well they match (as textured and plain regions of a poster do).
void tiles(std::vector<FeatureGrid>& desired, std::vector<FeatureGrid>& current) {
  Rng rng(5);
  for (int t = 0; t < kSide * kSide; ++t) {
    FeatureGrid d(kPatches, kPatches, kDim), c(kPatches, kPatches, kDim);
    const double noise = 0.05 + 0.04 * ((t * 7) % 36);
    for (size_t i = 0; i < d.data.size(); ++i) {
      d.data[i] = static_cast<float>(rng.normal());
      c.data[i] = d.data[i] + static_cast<float>(noise * rng.normal());
    }
    desired.push_back(std::move(d));
    current.push_back(std::move(c));
  }
}

TiledMatching pass(const std::vector<FeatureGrid>& d, const std::vector<FeatureGrid>& c, std::vector<bool> active) {
  const TileGrid grid{kSide, kSide, 16 * kPatches, {1440, 1080}};
  Rng rng(11);
  TileMatchOptions options;
  options.active = std::move(active);
  return matchTiles(d, c, grid, grid, 16, 24, Binning::None, rng, options);
}

TEST(TileSchedule, KeptMatchesEqualTheAllTilesPassWhenTheScheduleHoldsTheirTiles) {
  std::vector<FeatureGrid> d, c;
  tiles(d, c);
  const TiledMatching all = pass(d, c, std::vector<bool>(36, true));
  ASSERT_EQ(all.matches.size(), 24u);
  std::vector<bool> feeders(36, false);
  for (const auto& m : all.matches) feeders[static_cast<size_t>(m.tile)] = true;
  const int fed = static_cast<int>(std::count(feeders.begin(), feeders.end(), true));
  EXPECT_LT(fed, 24);  // several matches per feeding tile: many tiles feed nothing
  // The feeders alone, and the feeders plus some others, with the others' grids left empty.
  for (const int extra : {0, 5}) {
    std::vector<bool> active = feeders;
    for (int t = 0, added = 0; t < 36 && added < extra; ++t)
      if (!active[static_cast<size_t>(t)]) active[static_cast<size_t>(t)] = true, ++added;
    std::vector<FeatureGrid> sparse = c;
    for (size_t t = 0; t < 36; ++t)
      if (!active[t]) sparse[t] = FeatureGrid();
    const TiledMatching some = pass(d, sparse, active);
    ASSERT_EQ(some.matches.size(), all.matches.size()) << extra;
    for (size_t i = 0; i < all.matches.size(); ++i) {
      EXPECT_EQ(some.matches[i].tile, all.matches[i].tile) << extra << " " << i;
      EXPECT_EQ(some.matches[i].current, all.matches[i].current) << extra << " " << i;
      EXPECT_EQ(some.matches[i].desired, all.matches[i].desired) << extra << " " << i;
    }
    EXPECT_LT(some.candidates, all.candidates);
  }
  // Without one feeding tile the kept set changes.
  std::vector<bool> missing = feeders;
  missing[static_cast<size_t>(all.matches.front().tile)] = false;
  const TiledMatching less = pass(d, c, missing);
  for (const auto& m : less.matches) EXPECT_NE(m.tile, all.matches.front().tile);
}

Correspondences keptFrom(const std::vector<int>& tile_ids, double cosine) {
  Correspondences c;
  for (const int t : tile_ids) {
    Correspondence m;
    m.tile = t;
    m.score = cosine;
    c.push_back(m);
  }
  return c;
}

int count(const std::vector<bool>& v) { return static_cast<int>(std::count(v.begin(), v.end(), true)); }

TEST(TileSchedule, SchedulesFeedersAndARotatingShareWithFullPassesWhenTheSetDegrades) {
  TileScheduleParams p;
  p.full_every = 4;
  TileScheduler s(36, p);
  EXPECT_EQ(count(s.next()), 36);  // the first pass is full
  EXPECT_TRUE(s.lastWasFull());
  std::vector<int> fed;
  for (int i = 0; i < 24; ++i) fed.push_back((i * 5) % 12);  // 24 kept from tiles 0..11
  s.observe(keptFrom(fed, 0.8), 24);
  std::set<int> shared;
  for (int pass = 0; pass < 3; ++pass) {
    const std::vector<bool> a = s.next();
    EXPECT_FALSE(s.lastWasFull());
    EXPECT_EQ(count(a), 12 + 6);  // the 12 feeders and 6 more
    for (int t = 0; t < 12; ++t) EXPECT_TRUE(a[static_cast<size_t>(t)]);
    for (int t = 12; t < 36; ++t)
      if (a[static_cast<size_t>(t)]) shared.insert(t);
    s.observe(keptFrom(fed, 0.79), 24);
  }
  EXPECT_EQ(shared.size(), 18u);   // the share rotates over the other tiles
  EXPECT_EQ(count(s.next()), 36);  // full_every
  EXPECT_TRUE(s.lastWasFull());
  s.observe(keptFrom(fed, 0.8), 24);
  EXPECT_FALSE((s.next(), s.lastWasFull()));
  s.observe(keptFrom(fed, 0.7), 24);  // the mean cosine fell by more than 0.05
  EXPECT_EQ(count(s.next()), 36);
  s.observe(keptFrom(fed, 0.8), 24);
  s.next();
  s.observe(keptFrom({1, 2, 3}, 0.8), 24);  // fewer than K kept
  EXPECT_EQ(count(s.next()), 36);
  EXPECT_THROW(TileScheduler(0, p), Error);
}

TEST(TileSchedule, ASeedIsTheFirstPassAndTheReferenceUntilTheFirstFullPass) {
  TileScheduler s(36, TileScheduleParams{});
  std::vector<bool> seed(36, false);
  for (int t : {3, 4, 9, 10, 15, 16}) seed[static_cast<size_t>(t)] = true;
  EXPECT_THROW(s.seed(std::vector<bool>(35, true)), Error);
  s.seed(seed);
  EXPECT_EQ(s.next(), seed);  // the seed alone, no share
  EXPECT_FALSE(s.lastWasFull());
  std::vector<int> fed;
  for (int i = 0; i < 24; ++i) fed.push_back(std::vector<int>{3, 4, 9, 10, 15, 16}[static_cast<size_t>(i % 6)]);
  s.observe(keptFrom(fed, 0.8), 24);
  std::vector<bool> a = s.next();  // feeders and the share, no full pass
  EXPECT_FALSE(s.lastWasFull());
  EXPECT_EQ(count(a), 6 + 6);
  s.observe(keptFrom(fed, 0.7), 24);  // 0.1 below the seeded pass's mean cosine: a full pass
  EXPECT_EQ(count(s.next()), 36);
  s.seed(seed);  // a pass has run: ignored
  s.observe(keptFrom(fed, 0.8), 24);
  EXPECT_NE(s.next(), seed);

  TileScheduler none(36, TileScheduleParams{});
  none.seed(std::vector<bool>(36, false));  // an empty seed: the first pass stays full
  EXPECT_EQ(count(none.next()), 36);
}

TEST(TileGrid, TileAtMapsImagePixelsThroughTheCanvas) {
  const TileGrid grid{6, 6, 256, {1440, 1080}};  // canvas 1536 x 1536
  EXPECT_EQ(grid.tileAt(0, 0), 0);
  EXPECT_EQ(grid.tileAt(1439.9, 1079.9), 35);
  EXPECT_EQ(grid.tileAt(239.0, 0), 0);       // 239 px -> 254.9 on the canvas: tile column 0
  EXPECT_EQ(grid.tileAt(241.0, 0), 1);       // 257.1 on the canvas
  EXPECT_EQ(grid.tileAt(0, 181.0), 6);       // 257.4 on the canvas: tile row 1
  EXPECT_EQ(grid.tileAt(-5, 2000), 30);      // clamped to the grid
  EXPECT_EQ(grid.tileAt(1e300, -1e300), 5);  // far off, still clamped (no integer overflow)
  EXPECT_EQ(grid.tileAt(std::nan(""), 10), -1);
}

}  // namespace
}  // namespace artvs
