#include "artvs/servoing/vit_methods.h"

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"
#include "artvs/core/timer.h"
#include "artvs/matching/best_buddies.h"
#include "artvs/matching/geometric_filter.h"
#include "artvs/matching/subpixel_refinement.h"
#include "artvs/roi/roi_box.h"
#include "artvs/servoing/view_rectification.h"

namespace artvs {

void validate(const VitMethodParams& p) {
  if ((p.size.width != 0 || p.size.height != 0) && (p.size.width <= 0 || p.size.height <= 0))
    throw Error("ViT method: size must be positive (or 0 x 0 for the backbone's native size)");
  if (p.matches < 4) throw Error("ViT method: matches (K) must be at least 4");
  if (p.align_matches <= 0) throw Error("ViT method: align_matches must be positive");
  if (!(p.tau > 0 && p.tau < 1)) throw Error("ViT method: tau must lie in (0, 1)");
  if (p.grid < 0) throw Error("ViT method: grid must be 0 (paper eq. 5) or positive");
  if (!(p.tile_schedule_params.share >= 0 && p.tile_schedule_params.share <= 1))
    throw Error("ViT method: tile_share must lie in [0, 1]");
  if (p.tile_schedule_params.full_every < 1) throw Error("ViT method: tile_full_every must be at least 1");
  if (!(p.filter_tolerance > 0)) throw Error("ViT method: filter_tolerance must be positive");
  if (!(p.tiled_filter_tolerance > 0)) throw Error("ViT method: tiled_filter_tolerance must be positive");
  if (p.align_size < 0) throw Error("ViT method: align_size must be 0 (the single-pass input) or positive");
  if (p.min_matches < 1) throw Error("ViT method: min_matches must be at least 1");
  if (!(p.roi_padding >= 0 && p.roi_padding <= 1)) throw Error("ViT method: roi_padding must lie in [0, 1]");
  if (!(p.roi_current_padding >= 0 && p.roi_current_padding <= 1))
    throw Error("ViT method: roi_current_padding must lie in [0, 1]");
  if (p.roi_max_side < 1) throw Error("ViT method: roi_max_side must be at least 1");
  if (p.coarse_fallback_size < 0) throw Error("ViT method: coarse_fallback_size must be 0 (off) or positive");
  if (p.coarse_fallback_after < 1) throw Error("ViT method: coarse_fallback_after must be at least 1");
  validate(alignmentParams(p, {}));
}

void applyAlignmentPreset(const std::string& name, VitMethodParams& p) {
  if (name == "paper") {
    p.align_spacing = 90;
    p.align_score = AlignmentScore::SelectedPairs;
    p.align_refine = false;
    p.align_size = 0;
    p.align_rescore = 0;
    p.align_rectify = false;
  } else if (name == "fine" || name == "fine-1024" || name == "fine-1024-rescored" || name == "fine-1024-rectified") {
    p.align_spacing = 30;
    p.align_score = AlignmentScore::Consistent;
    p.align_refine = true;
    p.align_size = name == "fine" ? 512 : 1024;
    p.align_rescore = name == "fine-1024-rescored" || name == "fine-1024-rectified" ? 3 : 0;
    p.align_rectify = name == "fine-1024-rectified";
  } else {
    std::string names;
    for (const std::string& n : alignmentPresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw Error("setting 'alignment': expected one of " + names + ", got '" + name + "'");
  }
}

const std::vector<std::string>& alignmentPresetNames() {
  static const std::vector<std::string> names = {"paper", "fine", "fine-1024", "fine-1024-rescored",
                                                 "fine-1024-rectified"};
  return names;
}

bool isBuiltinBackbone(const std::string& backbone) { return backbone == "builtin" || backbone == "builtin-centred"; }

std::string defaultAlignmentPreset(const std::string& backbone) {
  return isBuiltinBackbone(backbone) ? "fine-1024-rectified" : "paper";
}

RotationAlignmentParams alignmentParams(const VitMethodParams& p, cv::Size input) {
  return {input, p.align_matches, p.binning, p.align_score, p.align_spacing, p.align_refine, p.align_rescore};
}

namespace {

void checkParams(const VitMethodParams& p, const Backbone& b) {
  validate(p);
  const int ps = b.patchSize();
  if (p.size.width % ps != 0 || p.size.height % ps != 0)
    throw Error("ViT method: size must be positive multiples of the patch size " + std::to_string(ps));
  if (p.align_size % ps != 0)
    throw Error("ViT method: align_size must be a multiple of the patch size " + std::to_string(ps));
  if (p.coarse_fallback_size % ps != 0)
    throw Error("ViT method: coarse_fallback_size must be a multiple of the patch size " + std::to_string(ps));
}

std::shared_ptr<Backbone> requireBackbone(std::shared_ptr<Backbone> b) {
  if (!b) throw Error("ViT method: no backbone");
  return b;
}

// The single-pass network input for an image of `image` size (METHOD.md section 2 preprocessing).
cv::Size singlePassInput(const VitMethodParams& p, const Backbone& b, cv::Size image) {
  if (p.size.width > 0) return p.size;
  const int s = b.nativeSize(), ps = b.patchSize();
  if (!p.preserve_aspect || image.width == image.height) return {s, s};
  const auto longSide = [&](int num, int den) {
    return std::max(ps, static_cast<int>(std::lround(static_cast<double>(s) * num / den / ps)) * ps);
  };
  return image.width > image.height ? cv::Size(longSide(image.width, image.height), s)
                                    : cv::Size(s, longSide(image.height, image.width));
}

void checkImage(const cv::Mat& image, const char* what) {
  if (image.empty() || image.type() != CV_8UC3)
    throw Error(std::string("ViT method: ") + what + " image must be 8-bit BGR");
}

// One single pass: global best buddies between desired and current grids, K sampled, mapped to original pixels.
// `keep`: the desired patches that may match (ROI mode), empty: all.
MethodStep singlePassStep(Backbone& backbone, const FeatureGrid& desired, cv::Size desired_size, const cv::Mat& current,
                          cv::Size input, const VitMethodParams& p, Rng& rng, SimilarityWorkspace& workspace,
                          const std::vector<bool>& keep) {
  MethodStep step;
  step.phase = Phase::Coarse;
  Stopwatch clock;
  const FeatureGrid grid = backbone.extract(std::vector<cv::Mat>{current}, input).front();
  step.detect_s = clock.seconds();
  clock.restart();
  patchSimilarity(desired, grid, p.binning, workspace);
  const PatchMatches buddies = bestBuddies(workspace.similarity, keep);
  step.candidates = static_cast<int>(buddies.size());
  if (step.candidates >= p.min_matches) {
    const int ps = backbone.patchSize();
    const PatchGeometry desired_geometry =
        PatchGeometry::forInput(desired.cols, ps, input.width, input.height, desired_size.width, desired_size.height);
    const PatchGeometry current_geometry =
        PatchGeometry::forInput(grid.cols, ps, input.width, input.height, current.cols, current.rows);
    // Filter off (the paper): the buddies themselves, not a copy (this runs every coarse iteration).
    PatchMatches kept;
    if (p.match_filter == MatchFilter::Homography) {
      const double patch_px = 0.5 * (desired_geometry.scale.x() + desired_geometry.scale.y()) * ps;
      const std::vector<bool> inlier = homographyInliers(toCorrespondences(buddies, desired_geometry, current_geometry),
                                                         p.filter_tolerance * patch_px);
      for (size_t i = 0; i < buddies.size(); ++i)
        if (inlier[i]) kept.push_back(buddies[i]);
    }
    const PatchMatches& pool = p.match_filter == MatchFilter::None ? buddies : kept;
    if (static_cast<int>(pool.size()) >= p.min_matches)
      step.matches = toCorrespondences(sampleMatches(pool, p.matches, rng), desired_geometry, current_geometry);
  }
  step.match_s = clock.seconds();
  return step;
}

// The desired side of a run: the whole image, or (ROI mode) the crop of the padded target box with its mask.
RoiTarget desiredTarget(const Frame& desired, const VitMethodParams& p, const std::string& method) {
  RoiTarget t;
  if (!p.roi) {
    t.image = desired.image.clone();
    return t;
  }
  if (!desired.roi) throw Error(method + ": ROI mode needs the desired frame's target box");
  const cv::Size size = desired.image.size();
  const cv::Rect2d box = clipBox(*desired.roi, size);
  cv::Mat mask;
  if (desired.roi_mask.empty()) {
    mask = cv::Mat::zeros(size, CV_8UC1);
    mask(pixelRect(box, size)).setTo(255);
  } else {
    checkMask(desired.roi_mask, size);
    mask = desired.roi_mask;
  }
  const cv::Rect crop = pixelRect(padBox(box, p.roi_padding, size), size);
  t.image = desired.image(crop).clone();
  t.mask = mask(crop).clone();
  if (cv::countNonZero(t.mask) == 0) throw Error(method + ": the ROI mask has no target pixel inside the box");
  t.offset = crop.tl();
  t.box = box.size();
  return t;
}

// The current side of an iteration: the whole image, or (ROI mode) the crop of the tracked box.
struct CurrentView {
  cv::Mat image;
  cv::Point2d offset{0, 0};
};

CurrentView currentView(const Frame& current, const VitMethodParams& p, const std::string& method) {
  if (!p.roi) return {current.image, {0, 0}};
  if (!current.roi) throw Error(method + ": ROI mode needs the current frame's tracked box");
  const cv::Size size = current.image.size();
  const cv::Rect r = pixelRect(padBox(clipBox(*current.roi, size), p.roi_current_padding, size), size);
  return {current.image(r), r.tl()};
}

// Crop pixels to image pixels: the crops' offsets (their scale is already undone by the patch geometry).
void shiftToImage(Correspondences& matches, const RoiTarget& desired, const CurrentView& current) {
  for (Correspondence& c : matches) {
    c.desired += Eigen::Vector2d(desired.offset.x, desired.offset.y);
    c.current += Eigen::Vector2d(current.offset.x, current.offset.y);
  }
}

// The first scheduled tiled pass (OURS, docs/camera-rate.md "Tile scheduling"): the tiles that hold the desired
// points of the coarse step that switched, the ones holding most first, as many as twice the fewest tiles whose
// quotas give k matches (12 for K = 24, K_t = 4). After an 80 % drop the current points lie near their desired ones,
// so those tiles hold the scene's most matchable texture. Fewer such tiles than the fewest needed: no seed (a full
// pass), since the pass could not keep k matches.
std::vector<bool> seedTiles(const Correspondences& coarse, const TileGrid& grid, cv::Point2d offset, int k) {
  std::vector<int> count(static_cast<size_t>(grid.count()), 0);
  for (const Correspondence& m : coarse) {
    const int t = grid.tileAt(m.desired.x() - offset.x, m.desired.y() - offset.y);
    if (t >= 0) ++count[static_cast<size_t>(t)];
  }
  std::vector<int> order;
  for (int t = 0; t < grid.count(); ++t)
    if (count[static_cast<size_t>(t)] > 0) order.push_back(t);
  const int fewest = (k + tileQuota(k, grid.count()) - 1) / tileQuota(k, grid.count());
  std::vector<bool> seed(static_cast<size_t>(grid.count()), false);
  if (static_cast<int>(order.size()) < fewest) return seed;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return count[static_cast<size_t>(a)] > count[static_cast<size_t>(b)]; });
  order.resize(std::min(order.size(), static_cast<size_t>(2 * fewest)));
  for (int t : order) seed[static_cast<size_t>(t)] = true;
  return seed;
}

// The coarse grid's patches on the target (ROI mode with a mask), empty otherwise.
std::vector<bool> coarseKeep(const RoiTarget& t, const FeatureGrid& grid) {
  if (t.mask.empty()) return {};
  return patchMask(t.mask, {0, 0, static_cast<double>(t.mask.cols), static_cast<double>(t.mask.rows)}, grid.cols,
                   grid.rows);
}

// A view as alignment sees it: the image (ROI mode: the crop), and its depth and intrinsics where known.
struct AlignmentView {
  const cv::Mat& image;
  const cv::Mat& depth;
  const std::optional<CameraIntrinsics>& camera;
};

std::optional<ViewPlane> planeOf(const AlignmentView& v) {
  if (!v.camera || v.depth.empty()) return std::nullopt;
  return fitViewPlane(v.depth, *v.camera);
}

// Rotation alignment at the single-pass input (the reference) or at align_size, for which the desired image's
// features are taken here (alignment runs once per run; so does the optional rectification of both views).
RotationAlignment alignWith(Backbone& backbone, const FeatureGrid& desired, const AlignmentView& desired_view,
                            const AlignmentView& current_view, cv::Size input, const VitMethodParams& p, Rng& rng) {
  checkImage(current_view.image, "current");
  const cv::Size align_input = p.align_size > 0 ? cv::Size(p.align_size, p.align_size) : input;
  cv::Mat desired_image = desired_view.image, current = current_view.image;
  double tilt = -1;
  bool desired_warped = false;
  if (p.align_rectify && !p.roi) {  // ROI mode compares crops, whose intrinsics the plane fit does not know
    const std::optional<ViewPlane> d = planeOf(desired_view), c = planeOf(current_view);
    if (d && c) {
      // A desired view that already faces its plane is kept as it is (no resampling).
      if (d->tiltDeg() > 0.5) {
        desired_image = warpView(desired_image, rectifyingHomography(*d, *desired_view.camera, 1.0));
        desired_warped = true;
      }
      // The current view rectified at the desired view's distance and focal length: the same scale on the plane.
      const double zoom = (c->distance / d->distance) * (desired_view.camera->fx / current_view.camera->fx);
      current = warpView(current, rectifyingHomography(*c, *current_view.camera, zoom));
      tilt = c->tiltDeg();
    }
  }
  const FeatureGrid desired_at_input = align_input == input && !desired_warped
                                           ? desired
                                           : backbone.extract(std::vector<cv::Mat>{desired_image}, align_input).front();
  RotationAlignment a =
      alignRotation(backbone, desired_at_input, desired_image.size(), current, alignmentParams(p, align_input), rng);
  a.rectified_tilt = tilt;
  return a;
}

}  // namespace

// ---- ViT-VS ----

VitVsMethod::VitVsMethod(std::shared_ptr<Backbone> backbone, const VitMethodParams& params)
    : backbone_(requireBackbone(std::move(backbone))), params_(params) {
  checkParams(params_, *backbone_);
  if (params_.phase != Phase::Coarse) throw Error("vitvs: phase tiled applies to artvs only");
  if (params_.coarse_fallback_size > 0) throw Error("vitvs: coarse_fallback_size applies to artvs only");
}

void VitVsMethod::setDesired(const Frame& desired, uint64_t seed) {
  checkImage(desired.image, "desired");
  rng_ = Rng(seed);
  target_ = desiredTarget(desired, params_, name());
  desired_size_ = target_.image.size();
  input_ = singlePassInput(params_, *backbone_, desired_size_);
  desired_image_ = target_.image;
  desired_depth_ = desired.depth;
  desired_camera_ = desired.camera;
  desired_ = backbone_->extract(std::vector<cv::Mat>{desired_image_}, input_).front();
  keep_ = coarseKeep(target_, desired_);
}

std::optional<RotationAlignment> VitVsMethod::alignRotation(const Frame& current) {
  if (desired_.empty()) throw Error("vitvs: alignRotation before setDesired");
  checkImage(current.image, "current");
  return alignWith(*backbone_, desired_, {desired_image_, desired_depth_, desired_camera_},
                   {currentView(current, params_, name()).image, current.depth, current.camera}, input_, params_, rng_);
}

MethodStep VitVsMethod::match(const Frame& current) {
  if (desired_.empty()) throw Error("vitvs: match before setDesired");
  checkImage(current.image, "current");
  const CurrentView view = currentView(current, params_, name());
  MethodStep step =
      singlePassStep(*backbone_, desired_, desired_size_, view.image, input_, params_, rng_, similarity_, keep_);
  shiftToImage(step.matches, target_, view);
  return step;
}

// ---- ART-VS ----

ArtVsMethod::ArtVsMethod(std::shared_ptr<Backbone> backbone, const VitMethodParams& params,
                         std::shared_ptr<Backbone> tiled_backbone)
    : backbone_(requireBackbone(std::move(backbone))),
      tiled_backbone_(tiled_backbone ? std::move(tiled_backbone) : backbone_),
      params_(params),
      phase_(params.phase) {
  checkParams(params_, *backbone_);
  if (tiled_backbone_->patchSize() != backbone_->patchSize() ||
      tiled_backbone_->nativeSize() != backbone_->nativeSize())
    throw Error("artvs: the tiled-phase backbone must have the same patch size and native size as the coarse one");
  shared_workspace_ = tiled_backbone_ != backbone_ && tiled_backbone_->shareWorkspaceWith(*backbone_);
}

void ArtVsMethod::setDesired(const Frame& desired, uint64_t seed) {
  checkImage(desired.image, "desired");
  rng_ = Rng(seed);
  target_ = desiredTarget(desired, params_, name());
  // One copy of the desired image: without the ROI mode the target is the whole image.
  desired_image_ = params_.roi ? desired.image.clone() : target_.image;
  desired_depth_ = desired.depth;
  desired_camera_ = desired.camera;
  input_ = singlePassInput(params_, *backbone_, target_.image.size());
  desired_coarse_ = backbone_->extract(std::vector<cv::Mat>{target_.image}, input_).front();
  coarse_keep_ = coarseKeep(target_, desired_coarse_);
  const int s = backbone_->nativeSize();
  tile_options_ = {};
  if (params_.roi) {
    // The grid follows the unpadded target box (the reference); the padded crop is what gets tiled.
    const RoiGrid g = roiGrid(target_.box, s, params_.matches, params_.roi_max_side);
    desired_tiles_ = {g.cols, g.rows, s, target_.image.size()};
    tile_options_.quota = g.per_tile;
    const int side = s / backbone_->patchSize();
    const double tw = static_cast<double>(target_.mask.cols) / g.cols,
                 th = static_cast<double>(target_.mask.rows) / g.rows;
    for (int t = 0; t < desired_tiles_.count(); ++t)
      tile_options_.desired_keep.push_back(
          patchMask(target_.mask, {(t % g.cols) * tw, (t / g.cols) * th, tw, th}, side, side));
  } else {
    desired_tiles_ = params_.preserve_aspect && params_.grid == 0
                         ? roiTileGrid(desired_image_.size(), s)
                         : squareTileGrid(desired_image_.size(), s, params_.grid);
  }
  desired_tile_features_.clear();
  scheduler_.reset();
  switch_matches_.clear();
  phase_ = params_.phase;
  e0_.reset();
  fallback_input_ = {params_.coarse_fallback_size, params_.coarse_fallback_size};
  desired_fallback_ = {};
  fallback_keep_.clear();
  fallen_back_ = false;
  coarse_steps_ = 0;
}

std::optional<RotationAlignment> ArtVsMethod::alignRotation(const Frame& current) {
  if (desired_coarse_.empty()) throw Error("artvs: alignRotation before setDesired");
  checkImage(current.image, "current");
  if (phase_ == Phase::Coarse) e0_.reset();
  return alignWith(*backbone_, desired_coarse_, {target_.image, desired_depth_, desired_camera_},
                   {currentView(current, params_, name()).image, current.depth, current.camera}, input_, params_, rng_);
}

MethodStep ArtVsMethod::match(const Frame& current) {
  if (desired_coarse_.empty()) throw Error("artvs: match before setDesired");
  checkImage(current.image, "current");
  return phase_ == Phase::Coarse ? matchCoarse(current) : matchTiled(current);
}

MethodStep ArtVsMethod::coarsePass(const Frame& current) {
  const CurrentView view = currentView(current, params_, name());
  MethodStep step = fallen_back_ ? singlePassStep(*backbone_, desired_fallback_, target_.image.size(), view.image,
                                                  fallback_input_, params_, rng_, similarity_, fallback_keep_)
                                 : singlePassStep(*backbone_, desired_coarse_, target_.image.size(), view.image, input_,
                                                  params_, rng_, similarity_, coarse_keep_);
  shiftToImage(step.matches, target_, view);
  step.coarse_fallback = fallen_back_;
  return step;
}

void ArtVsMethod::fallBack() {
  desired_fallback_ = backbone_->extract(std::vector<cv::Mat>{target_.image}, fallback_input_).front();
  fallback_keep_ = coarseKeep(target_, desired_fallback_);
  fallen_back_ = true;
  e0_.reset();  // the native pass's e_0 may come from wrong matches (that is why it fell back)
}

MethodStep ArtVsMethod::matchCoarse(const Frame& current) {
  const bool may_fall_back = params_.coarse_fallback_size > 0 && !fallen_back_;
  if (may_fall_back && ++coarse_steps_ > params_.coarse_fallback_after) fallBack();
  MethodStep step = coarsePass(current);
  if (step.matches.empty() && may_fall_back && !fallen_back_) {
    // The native pass gives no command: this iteration already runs at the fallback input.
    fallBack();
    const double native_detect_s = step.detect_s, native_match_s = step.match_s;
    step = coarsePass(current);
    step.detect_s += native_detect_s;
    step.match_s += native_match_s;
  }
  if (step.matches.empty()) return step;  // a skipped iteration neither sets e_0 nor switches
  // Paper eq. 6 and section "Coarse Phase": e_0 at the first successful iteration, one switch when e_t/e_0 < tau.
  const double e = meanPixelError(step.matches);
  if (!e0_) {
    e0_ = e;
  } else if (e < params_.tau * *e0_) {
    phase_ = Phase::Tiled;  // permanent; this step's matches are still the coarse ones
    if (params_.tile_schedule) switch_matches_ = step.matches;
  }
  return step;
}

MethodStep ArtVsMethod::matchTiled(const Frame& current) {
  MethodStep step;
  step.phase = Phase::Tiled;
  Stopwatch clock;
  // Desired tiles are encoded once (METHOD.md section 5: the reference recomputes them every iteration).
  if (desired_tile_features_.empty())
    desired_tile_features_ = tiled_backbone_->extract(cutTiles(target_.image, desired_tiles_),
                                                      {desired_tiles_.tile_size, desired_tiles_.tile_size});
  const CurrentView view = currentView(current, params_, name());
  TileGrid current_tiles = desired_tiles_;
  current_tiles.image = view.image.size();
  std::vector<cv::Mat> cut = cutTiles(view.image, current_tiles);
  std::vector<FeatureGrid> tiles;
  if (params_.tile_schedule) {
    // Only the scheduled tiles go through the backbone; the others stay empty grids that matching skips.
    if (!scheduler_) {
      scheduler_.emplace(current_tiles.count(), params_.tile_schedule_params);
      scheduler_->seed(seedTiles(switch_matches_, desired_tiles_, target_.offset, params_.matches));
    }
    tile_options_.active = scheduler_->next();
    std::vector<cv::Mat> wanted;
    for (size_t t = 0; t < cut.size(); ++t)
      if (tile_options_.active[t]) wanted.push_back(cut[t]);
    std::vector<FeatureGrid> computed =
        tiled_backbone_->extract(wanted, {current_tiles.tile_size, current_tiles.tile_size});
    tiles.resize(cut.size());
    for (size_t t = 0, k = 0; t < cut.size(); ++t)
      if (tile_options_.active[t]) tiles[t] = std::move(computed[k++]);
    step.tiles = static_cast<int>(wanted.size());
  } else {
    tiles = tiled_backbone_->extract(cut, {current_tiles.tile_size, current_tiles.tile_size});
    step.tiles = static_cast<int>(cut.size());
  }
  step.tiles_total = static_cast<int>(cut.size());
  step.detect_s = clock.seconds();
  clock.restart();
  // With the filter the whole pool is drawn (every tile's K_t), filtered, and cut to K below; without it, the K
  // best straight away (the same K: the pool is sorted best first either way).
  const bool filter = params_.tiled_filter == MatchFilter::Homography;
  const int quota = tile_options_.quota > 0 ? tile_options_.quota : tileQuota(params_.matches, current_tiles.count());
  TiledMatching m =
      matchTiles(desired_tile_features_, tiles, desired_tiles_, current_tiles, tiled_backbone_->patchSize(),
                 filter ? quota * current_tiles.count() : params_.matches, params_.binning, rng_, tile_options_);
  if (filter) {
    const double patch_px =
        static_cast<double>(tiled_backbone_->patchSize()) * current_tiles.image.width / current_tiles.canvas().width;
    const std::vector<bool> inlier = homographyInliers(m.matches, params_.tiled_filter_tolerance * patch_px);
    Correspondences kept;
    for (size_t i = 0; i < m.matches.size() && static_cast<int>(kept.size()) < params_.matches; ++i)
      if (inlier[i]) kept.push_back(m.matches[i]);
    m.matches = std::move(kept);
  }
  if (scheduler_) scheduler_->observe(m.matches, params_.matches);
  step.candidates = m.candidates;
  shiftToImage(m.matches, target_, view);
  if (params_.refine_matches) m.matches = refineMatches(desired_image_, current.image, m.matches);
  if (static_cast<int>(m.matches.size()) >= params_.min_matches) step.matches = std::move(m.matches);
  step.match_s = clock.seconds();
  return step;
}

}  // namespace artvs
