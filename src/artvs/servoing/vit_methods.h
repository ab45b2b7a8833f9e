#pragma once
// The two ViT servoing methods (METHOD.md sections 3-5 and 8): ViT-VS (one single pass, global best buddies) and
// ART-VS (coarse single pass until e_t / e_0 < tau, then tiled refinement with tile-local matching).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "artvs/backbone/backbone.h"
#include "artvs/core/random.h"
#include "artvs/features/dense_descriptors.h"
#include "artvs/matching/geometric_filter.h"
#include "artvs/matching/tile_schedule.h"
#include "artvs/matching/tiling.h"
#include "artvs/servoing/rotation_alignment.h"
#include "artvs/servoing/servo_method.h"

namespace artvs {

// ViT-VS and ART-VS parameters. Field names are the preset keys (configs/*.yaml, `artvs sim --KEY`).
struct VitMethodParams {
  // Single-pass input (ViT-VS; ART-VS's coarse phase), sides multiples of the patch size, e.g. 308 x 308,
  // 518 x 518 or 1440 x 1072. 0 x 0: the backbone's native S x S.
  cv::Size size{0, 0};
  int matches = 24;           // K: correspondences per iteration
  int align_matches = 48;     // pairs per angle in rotation alignment
  double align_spacing = 90;  // rotation alignment's candidate spacing in degrees (90: the paper's four angles)
  bool align_refine = false;  // refine the chosen angle continuously (rotation_alignment.h)
  int align_rescore = 0;      // candidates scored again at their refined angles (rotation_alignment.h); 0: off
  // Warp both views to face their depth's dominant plane before scoring (view_rectification.h; needs depth and
  // intrinsics in both frames, else the views are scored as they are, as in ROI mode).
  bool align_rectify = false;
  // The coarse single pass's best buddies, filtered before the K are drawn (geometric_filter.h); none: the paper.
  MatchFilter match_filter = MatchFilter::None;
  double filter_tolerance = 1.0;  // in patches of the single pass (their size in original-image pixels)
  // ART-VS's tiled phase, OURS (issue 44): every tile's sampled candidates (K_t each) pooled, those off one RANSAC
  // homography dropped, then the K best kept. On an aliased or perturbed view the tiles' best buddies can hold many
  // wrong pairs that agree with no single motion, and a law on half-wrong points stalls far from the goal; none:
  // the K best of the pool as they are (the paper).
  MatchFilter tiled_filter = MatchFilter::None;
  double tiled_filter_tolerance = 0.8;  // in patches of the tiles (their size in original-image pixels)
  // ART-VS's tiled phase: move each current point to its best normalised cross-correlation with the desired
  // image around the desired point, to a fraction of a pixel (subpixel_refinement.h); off: the paper.
  bool refine_matches = false;
  int align_size = 0;  // rotation alignment's input side (a multiple of the patch size); 0: the single-pass input
  double tau = 0.20;   // ART-VS switches to tiles once e_t / e_0 < tau
  int grid = 0;        // ART-VS tiles per side; 0: paper eq. 5
  Binning binning = Binning::LogHierarchy1;
  AlignmentScore align_score = AlignmentScore::SelectedPairs;
  // Off (the reference): the 4:3 image is squashed to S x S and tiled n x n. On: the native input keeps the image
  // aspect (short side S, long side rounded to a multiple of the patch size) and tiles are ceil(W/S) x ceil(H/S).
  bool preserve_aspect = false;
  // ROI mode (METHOD.md section 7): both phases match inside the boxes the frames carry (Frame::roi); the desired
  // box padded by roi_padding of its size on each side, its mask's background patches suppressed; the tiled grid
  // from the unpadded desired box, each side clamped to [1, roi_max_side], K_t = max(1, floor(K / tiles)).
  bool roi = false;
  double roi_padding = 0.1;
  // The current crop is the tracked box padded by this (0: the reference, which pads the goal box only). Equal to
  // roi_padding, both crops frame the target alike, so that at the goal they hold the same patch grid.
  double roi_current_padding = 0;
  int roi_max_side = 5;
  int min_matches = 4;  // fewer: empty correspondences (the caller publishes zero velocity)
  // ART-VS coarse phase, OURS (issue 25): once the native pass gives no command (fewer best buddies than
  // min_matches) or the phase has not switched after coarse_fallback_after iterations, the rest of the coarse phase
  // runs at coarse_fallback_size x coarse_fallback_size, with e_0 measured afresh. A run whose native pass works
  // never pays for it. 0: off (the paper).
  int coarse_fallback_size = 0;
  int coarse_fallback_after = 200;
  Phase phase = Phase::Coarse;  // ART-VS: the phase a run starts in (tiled: offline steps, a restart near the goal)
  // ART-VS tiled phase, OURS (tile_schedule.h): compute only the tiles that fed the last kept set plus a rotating
  // share, with a full pass when the kept set degrades; off: every tile every pass (the paper).
  bool tile_schedule = false;
  TileScheduleParams tile_schedule_params;  // its share and full-pass period (settings tile_share, tile_full_every)
};

// The checks every ViT method applies (the ones that need no backbone); an Error naming the key.
void validate(const VitMethodParams& params);
// Named rotation alignment settings (preset key `alignment`): "paper" (the four quarter turns, mean cosine of the
// K sampled pairs, no refinement, at the single-pass input), "fine" (OURS: 30-degree candidates, the consistent
// score, refined, at 512 x 512; README "Rotation alignment"), "fine-1024" (the same at 1024 x 1024: far and
// perturbed views keep enough patches on the target), "fine-1024-rescored" (the same, its three best candidates
// scored again at their refined angles) or "fine-1024-rectified" (the same, both views first rectified to face
// their depth's plane: align_rectify). Any other name is an Error.
void applyAlignmentPreset(const std::string& name, VitMethodParams& params);
// The names applyAlignmentPreset takes, in the order above (for CLI checks and messages).
const std::vector<std::string>& alignmentPresetNames();
// The preset the settings layer (presets, CLI, Python, ROS) applies when none is named: "fine-1024-rectified" for the
// built-in backbones, where it wins on the development poster, "paper" for ViT checkpoints (the paper's method).
std::string defaultAlignmentPreset(const std::string& backbone);
// "builtin" or "builtin-centred": the training-free backbones, which get the settings layer's own defaults.
bool isBuiltinBackbone(const std::string& backbone);

// What the ViT methods match on the desired side: the whole image, or in ROI mode the crop of the padded target box
// with its place in the image and its mask.
struct RoiTarget {
  cv::Mat image;             // the desired image or its crop
  cv::Point2d offset{0, 0};  // where the crop starts in the image
  cv::Mat mask;              // ROI mode: the target mask over the crop (8-bit); empty: no suppression
  cv::Size2d box{0, 0};      // ROI mode: the unpadded target box's size (the tiled grid's)
};

// The rotation alignment settings of a method for a network input of `input`.
RotationAlignmentParams alignmentParams(const VitMethodParams& params, cv::Size input);

// ViT-VS: single pass at params.size, global best buddies, K random pairs per iteration.
class VitVsMethod : public ServoMethod {
 public:
  explicit VitVsMethod(std::shared_ptr<Backbone> backbone, const VitMethodParams& params = {});
  std::string name() const override { return "vitvs"; }
  MethodDescription describe() const override { return {name(), {backbone_->name()}, Phase::Coarse}; }
  size_t workspaceBytes() const override { return similarity_.bytes() + backbone_->workspaceBytes(); }
  void setDesired(const Frame& desired, uint64_t seed) override;
  std::optional<RotationAlignment> alignRotation(const Frame& current) override;
  MethodStep match(const Frame& current) override;

 private:
  std::shared_ptr<Backbone> backbone_;
  VitMethodParams params_;
  Rng rng_{0};
  cv::Size desired_size_, input_;
  cv::Mat desired_image_;  // for alignment at align_size
  cv::Mat desired_depth_;  // for the depth-rectified alignment, with the desired camera
  std::optional<CameraIntrinsics> desired_camera_;
  RoiTarget target_;        // ROI mode: the desired crop; otherwise the whole image
  std::vector<bool> keep_;  // ROI mode with a mask: the desired patches on the target
  FeatureGrid desired_;
  SimilarityWorkspace similarity_;  // the single pass's similarity matrices, kept across iterations
};

// ART-VS: coarse phase at native S, one permanent switch to the tiled refinement phase.
class ArtVsMethod : public ServoMethod {
 public:
  // tiled_backbone: the tiled phase's backbone, if it differs (same patch and native size); null: `backbone`.
  explicit ArtVsMethod(std::shared_ptr<Backbone> backbone, const VitMethodParams& params = {},
                       std::shared_ptr<Backbone> tiled_backbone = nullptr);
  std::string name() const override { return "artvs"; }
  MethodDescription describe() const override { return {name(), {backbone_->name(), tiled_backbone_->name()}, phase_}; }
  size_t workspaceBytes() const override {
    return similarity_.bytes() + backbone_->workspaceBytes() +
           (tiled_backbone_ != backbone_ && !shared_workspace_ ? tiled_backbone_->workspaceBytes() : 0);
  }
  void setDesired(const Frame& desired, uint64_t seed) override;
  // Also restarts the e_0 measurement while still coarse: e_0 is taken after alignment.
  std::optional<RotationAlignment> alignRotation(const Frame& current) override;
  MethodStep match(const Frame& current) override;

  Phase phase() const { return phase_; }
  // e_0: mean pixel error at the first successful coarse iteration after alignment; unset before it.
  std::optional<double> initialError() const { return e0_; }

 private:
  MethodStep matchCoarse(const Frame& current);
  MethodStep coarsePass(const Frame& current);
  void fallBack();  // the coarse phase moves to coarse_fallback_size for the rest of the run
  MethodStep matchTiled(const Frame& current);

  std::shared_ptr<Backbone> backbone_, tiled_backbone_;
  VitMethodParams params_;
  Rng rng_{0};
  cv::Mat desired_image_;
  cv::Mat desired_depth_;  // for the depth-rectified alignment, with the desired camera
  std::optional<CameraIntrinsics> desired_camera_;
  RoiTarget target_;               // ROI mode: the desired crop; otherwise the whole image
  std::vector<bool> coarse_keep_;  // ROI mode: the coarse grid's desired patches on the target
  TileMatchOptions tile_options_;  // ROI mode: K_t and the tiles' patch masks
  cv::Size input_;
  FeatureGrid desired_coarse_;
  TileGrid desired_tiles_;
  std::vector<FeatureGrid> desired_tile_features_;  // cached at the first tiled iteration
  std::optional<TileScheduler> scheduler_;          // tile_schedule: made at the first tiled iteration
  Correspondences switch_matches_;                  // the coarse step that switched (tile_schedule: the seed)
  Phase phase_ = Phase::Coarse;
  std::optional<double> e0_;
  // The coarse fallback (coarse_fallback_size): its input and desired grid (encoded when it starts), whether it has
  // started, and the coarse iterations so far.
  cv::Size fallback_input_;
  FeatureGrid desired_fallback_;
  std::vector<bool> fallback_keep_;
  bool fallen_back_ = false;
  int coarse_steps_ = 0;
  SimilarityWorkspace similarity_;  // the coarse phase's similarity matrices, kept across iterations
  bool shared_workspace_ = false;   // the two backbones keep one workspace (they never run at the same time)
};

}  // namespace artvs
