#pragma once
// Tile scheduling for the tiled phase (OURS, docs/camera-rate.md): with K = 24 and K_t = 4, the pass pools the
// best buddies of 36 tiles and keeps 24, so many tiles feed nothing. A scheduled pass computes only the tiles that
// fed the last kept set plus a rotating share of the others (coverage: a tile that would now win gets its turn), and
// a full pass whenever the kept set degrades: fewer than K kept, their mean cosine fallen by more than cosine_drop
// below the last full pass's, or full_every passes since the last full one. Off in the paper presets.
// The first pass may be seeded (seed()): only the tiles that hold the coarse phase's last matches. The first tiled
// result then comes in a fraction of a full pass's time, which is what the multi-rate loop waits for at the switch.
#include <vector>

#include "artvs/core/correspondence.h"

namespace artvs {

struct TileScheduleParams {
  double share = 1.0 / 6;     // of all tiles, added per pass in round-robin order (6 of 36)
  int full_every = 10;        // passes
  double cosine_drop = 0.05;  // mean cosine of the kept set below the last full pass's by more: full pass
};

class TileScheduler {
 public:
  TileScheduler(int tiles, const TileScheduleParams& params);

  // Before the first pass: compute only `tiles` in it (no share), as the reference the kept set is held to until the
  // first full pass. Ignored once a pass has run.
  void seed(const std::vector<bool>& tiles);
  // The tiles to compute in this pass (all of them when a full pass is due).
  std::vector<bool> next();
  // The pass's kept matches (Correspondence::tile and score set) out of k wanted.
  void observe(const Correspondences& kept, int k);
  bool lastWasFull() const { return last_full_; }

 private:
  int tiles_;
  TileScheduleParams params_;
  std::vector<bool> feeders_;  // the tiles of the last kept set
  bool full_due_ = true;
  bool last_full_ = false;
  bool seed_due_ = false, last_seed_ = false;
  bool started_ = false;  // a pass has run
  int since_full_ = 0;
  int cursor_ = 0;  // the round-robin share's next tile
  double full_cosine_ = 0;
};

}  // namespace artvs
