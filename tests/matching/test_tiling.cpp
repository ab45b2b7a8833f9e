#include <gtest/gtest.h>

#include <map>

#include <opencv2/imgproc.hpp>

#include "artvs/core/image_resize.h"
#include "artvs/matching/tiling.h"

using namespace artvs;

TEST(TileGrid, SideFollowsEquation5) {
  EXPECT_EQ(tileGridSide({1440, 1080}, 256), 6);
  EXPECT_EQ(tileGridSide({1440, 1080}, 224), 7);
  EXPECT_EQ(tileGridSide({256, 256}, 256), 1);
  EXPECT_EQ(tileGridSide({257, 100}, 256), 2);
  const TileGrid g = squareTileGrid({1440, 1080}, 256);
  EXPECT_EQ(g.cols, 6);
  EXPECT_EQ(g.rows, 6);
  EXPECT_EQ(g.canvas(), cv::Size(1536, 1536));
  EXPECT_EQ(squareTileGrid({1440, 1080}, 256, 4).count(), 16);
  const TileGrid roi = roiTileGrid({300, 900}, 256);  // a tall box: 2 x 4
  EXPECT_EQ(roi.cols, 2);
  EXPECT_EQ(roi.rows, 4);
  EXPECT_EQ(roi.canvas(), cv::Size(512, 1024));
}

TEST(TileGrid, TilesAreRowMajorAndCoverTheCanvas) {
  const TileGrid g = squareTileGrid({1440, 1080}, 256);
  EXPECT_EQ(g.tileRect(0), cv::Rect(0, 0, 256, 256));
  EXPECT_EQ(g.tileRect(1), cv::Rect(256, 0, 256, 256));
  EXPECT_EQ(g.tileRect(7), cv::Rect(256, 256, 256, 256));
  EXPECT_EQ(g.tileRect(35), cv::Rect(1280, 1280, 256, 256));
}

TEST(CutTiles, ResizesToCanvasAndCutsRowMajor) {
  // Paint each of the 3 x 3 regions of the original with its own grey: tile t must carry region t's grey.
  const TileGrid g = squareTileGrid({600, 450}, 200);  // n = 3, canvas 600 x 600
  ASSERT_EQ(g.cols, 3);
  cv::Mat img(450, 600, CV_8UC3);
  for (int t = 0; t < 9; ++t) img(cv::Rect((t % 3) * 200, (t / 3) * 150, 200, 150)).setTo(cv::Scalar::all(20 + 25 * t));
  const std::vector<cv::Mat> tiles = cutTiles(img, g);
  ASSERT_EQ(tiles.size(), 9u);
  for (int t = 0; t < 9; ++t) {
    EXPECT_EQ(tiles[t].size(), cv::Size(200, 200));
    EXPECT_EQ(tiles[t].type(), CV_8UC3);
    EXPECT_NEAR(tiles[t].at<cv::Vec3b>(100, 100)[0], 20 + 25 * t, 1) << t;
  }
}

TEST(ResizeAntialiased, AveragesWhenShrinking) {
  // A one-pixel checkerboard shrunk 4x must become uniform grey (aliasing would keep black or white).
  cv::Mat board(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) board.at<cv::Vec3b>(y, x) = cv::Vec3b::all((x + y) % 2 ? 255 : 0);
  const cv::Mat small = resizeAntialiased(board, {16, 16});
  double lo, hi;
  cv::minMaxLoc(small.reshape(1), &lo, &hi);
  EXPECT_GT(lo, 120);
  EXPECT_LT(hi, 135);
  EXPECT_EQ(resizeAntialiased(board, {16, 80}).size(), cv::Size(16, 80));
}

TEST(TileGrid, CoordinateRecoveryMapsEveryTilePatchBackToOriginalPixels) {
  // Independent formula: canvas pixel of patch (r, c) in tile (ti, tj) = (tj S + (c + 0.5) ps, ti S + (r + 0.5) ps),
  // then original = canvas * (W, H) / (n S).
  const int S = 256, ps = 16, W = 1440, H = 1080;
  for (const TileGrid& g : {squareTileGrid({W, H}, S), roiTileGrid({W, H}, S)}) {
    const int p = S / ps;
    for (int t = 0; t < g.count(); ++t) {
      const PatchGeometry geo = g.patchGeometry(t, ps);
      const int ti = t / g.cols, tj = t % g.cols;
      for (int r = 0; r < p; ++r)
        for (int c = 0; c < p; ++c) {
          const double cu = tj * S + (c + 0.5) * ps, cv_ = ti * S + (r + 0.5) * ps;
          const Eigen::Vector2d px = geo.pixel(r * p + c);
          ASSERT_NEAR(px.x(), cu * W / (g.cols * S), 1e-9);
          ASSERT_NEAR(px.y(), cv_ * H / (g.rows * S), 1e-9);
        }
    }
  }
}

TEST(TileQuota, IsAtLeastFour) {
  EXPECT_EQ(tileQuota(24, 36), 4);
  EXPECT_EQ(tileQuota(24, 4), 6);
  EXPECT_EQ(tileQuota(200, 36), 5);
  EXPECT_EQ(tileQuota(24, 1), 24);
}

TEST(SelectTiledMatches, RespectsQuotaAndKeepsTopKByCosine) {
  // 9 tiles; tile t has 3 t best buddies with cosine t + i / 100 (i < 3 t). K = 24 -> quota max(4, 2) = 4.
  std::vector<PatchMatches> per_tile(9);
  for (int t = 0; t < 9; ++t)
    for (int i = 0; i < 3 * t; ++i) per_tile[t].push_back({i, i, static_cast<float>(t + i / 100.0)});
  Rng rng(3);
  const auto sel = selectTiledMatches(per_tile, 24, rng);
  // Pool: tile 0 none, tile 1 three, tiles 2..8 four each = 31; keep 24.
  ASSERT_EQ(sel.size(), 24u);
  std::map<int, int> per;
  for (const auto& m : sel) ++per[m.tile];
  for (const auto& [t, n] : per) EXPECT_LE(n, 4) << "tile " << t;
  // Highest cosines come from the highest tiles: tiles 8..3 (6 x 4 = 24) fill the selection entirely.
  for (int t = 3; t <= 8; ++t) EXPECT_EQ(per[t], 4) << t;
  EXPECT_EQ(per.count(2), 0u);
  for (size_t i = 1; i < sel.size(); ++i) EXPECT_GE(sel[i - 1].match.cosine, sel[i].match.cosine);
  for (const auto& m : sel) {
    EXPECT_GE(m.match.cosine, static_cast<float>(m.tile));  // pairs stay with their tile
    EXPECT_LT(m.match.cosine, static_cast<float>(m.tile) + 0.5f);
  }
}

TEST(SelectTiledMatches, SmallPoolKeepsEverythingSampled) {
  std::vector<PatchMatches> per_tile(36);
  per_tile[5] = {{1, 1, 0.5f}, {2, 2, 0.9f}, {3, 3, 0.7f}, {4, 4, 0.1f}, {5, 5, 0.3f}, {6, 6, 0.2f}};
  per_tile[20] = {{7, 7, 0.8f}};
  Rng rng(1);
  const auto sel = selectTiledMatches(per_tile, 24, rng);
  ASSERT_EQ(sel.size(), 5u);  // 4 of tile 5 (quota) + 1 of tile 20
  int from5 = 0;
  for (const auto& m : sel) from5 += m.tile == 5;
  EXPECT_EQ(from5, 4);
  for (size_t i = 1; i < sel.size(); ++i) EXPECT_GE(sel[i - 1].match.cosine, sel[i].match.cosine);
}

TEST(MatchTiles, MatchesOnlyWithinTheSameTile) {
  // 2 x 2 tiles of 2 x 2 patches (S = 32, ps = 16). Every current tile holds the same 4 tokens, and desired tile t
  // holds them too: each tile's buddies are the identity, never a patch of another tile.
  const TileGrid g = squareTileGrid({64, 64}, 32);
  ASSERT_EQ(g.count(), 4);
  std::vector<FeatureGrid> d(4, FeatureGrid(2, 2, 4)), c(4, FeatureGrid(2, 2, 4));
  for (int t = 0; t < 4; ++t)
    for (int i = 0; i < 4; ++i) {
      d[t].data[i * 4 + i] = 1.0f;
      c[t].data[i * 4 + i] = 1.0f;
    }
  Rng rng(2);
  const TiledMatching m = matchTiles(d, c, g, g, 16, 24, Binning::None, rng);
  EXPECT_EQ(m.candidates, 16);
  ASSERT_EQ(m.matches.size(), 16u);
  for (const auto& x : m.matches) {
    EXPECT_NEAR((x.current - x.desired).norm(), 0.0, 1e-9);
    const cv::Rect r = g.tileRect(x.tile);
    EXPECT_TRUE(r.contains(cv::Point(static_cast<int>(x.current.x()), static_cast<int>(x.current.y()))));
  }
}
