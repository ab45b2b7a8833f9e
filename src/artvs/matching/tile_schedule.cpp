#include "artvs/matching/tile_schedule.h"

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"

namespace artvs {

TileScheduler::TileScheduler(int tiles, const TileScheduleParams& params)
    : tiles_(tiles), params_(params), feeders_(static_cast<size_t>(std::max(tiles, 0)), false) {
  if (tiles < 1) throw Error("tile schedule: no tiles");
  if (!(params.share >= 0 && params.share <= 1)) throw Error("tile schedule: share must lie in [0, 1]");
  if (params.full_every < 1) throw Error("tile schedule: full_every must be at least 1");
}

void TileScheduler::seed(const std::vector<bool>& tiles) {
  if (static_cast<int>(tiles.size()) != tiles_) throw Error("tile schedule: the seed does not have one flag per tile");
  if (started_ || std::find(tiles.begin(), tiles.end(), true) == tiles.end()) return;
  feeders_ = tiles;
  seed_due_ = true;
}

std::vector<bool> TileScheduler::next() {
  started_ = true;
  last_seed_ = seed_due_;
  if (seed_due_) {
    seed_due_ = false;
    last_full_ = false;
    return feeders_;
  }
  last_full_ = full_due_ || since_full_ + 1 >= params_.full_every;
  if (last_full_) return std::vector<bool>(static_cast<size_t>(tiles_), true);
  std::vector<bool> active = feeders_;
  // The share: the next tiles in round-robin order that are not feeders already.
  const int share = static_cast<int>(std::ceil(params_.share * tiles_));
  for (int added = 0, looked = 0; added < share && looked < tiles_; ++looked) {
    const size_t t = static_cast<size_t>(cursor_);
    cursor_ = (cursor_ + 1) % tiles_;
    if (!active[t]) active[t] = true, ++added;
  }
  return active;
}

void TileScheduler::observe(const Correspondences& kept, int k) {
  std::fill(feeders_.begin(), feeders_.end(), false);
  double cosine = 0;
  for (const Correspondence& m : kept) {
    if (m.tile >= 0 && m.tile < tiles_) feeders_[static_cast<size_t>(m.tile)] = true;
    cosine += m.score;
  }
  cosine = kept.empty() ? 0 : cosine / static_cast<double>(kept.size());
  if (last_full_ || last_seed_) {
    full_cosine_ = cosine;
    since_full_ = 0;
  } else {
    ++since_full_;
  }
  full_due_ = static_cast<int>(kept.size()) < k || cosine < full_cosine_ - params_.cosine_drop;
}

}  // namespace artvs
