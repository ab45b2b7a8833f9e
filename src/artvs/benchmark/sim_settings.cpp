#include "artvs/benchmark/sim_settings.h"

#include <cmath>
#include <optional>

#include <yaml-cpp/yaml.h>

#include "artvs/core/error.h"

namespace artvs {

const std::vector<std::pair<std::string, std::string>>& simSettingKeys() {
  static const std::vector<std::pair<std::string, std::string>> keys = {
      {"method", "oracle | sift | orb | akaze | vitvs | artvs"},
      {"label", "row name in reports (default: method)"},
      {"backbone", "ViT methods: builtin, builtin-centred or a checkpoint folder"},
      {"tiled_backbone",
       "ART-VS tiled phase only: another backbone, same patch and native size (default: backbone; builtin-centred for "
       "builtin)"},
      {"precision",
       "ViT checkpoint backbones' precision: f32 | bf16 (default: bf16 where the CPU has AVX512-BF16 or AMX-BF16, "
       "f32 elsewhere; the built-in backbones compute in f32)"},
      {"pos_interp",
       "position-table resize: hf (default) | official (DINOv2 torch.hub) | align-corners (C-RADIOv3 "
       "before June 2025)"},
      {"threads", "backbone threads (0: all cores)"},
      {"trials", "size N of the pose set (multiple of 4; the set depends on N)"},
      {"first", "only the first M poses of the N"},
      {"stride", "keep every S-th pose"},
      {"index", "run only this trial index (replay)"},
      {"perturb", "perturb the current images' texture (true/false)"},
      {"overflow", "8-bit overflow of the perturbation: wrap | clip"},
      {"seed", "run seed (perturbations, correspondence sampling)"},
      {"poster", "poster image (default: Solvay 1927 from visp-images-data)"},
      {"scene",
       "poster (SIMULATION.md) | cluttered (per trial: the target among distractors, ROI mode) | tabletop (3D "
       "objects, the grasp judged by geometry: docs/grasping.md)"},
      {"tabletop_category", "tabletop scene: the target's category, bottle | box"},
      {"tabletop_instance", "tabletop scene: the run's test object, 0 (the reference, moved) | 1-5 (another)"},
      {"tabletop_background", "tabletop scene: wood | foil | kraft | towel"},
      {"tabletop_distractors", "tabletop scene: distractor objects (default 4)"},
      {"clutter_objects", "cluttered scene: objects, the target included (default 5)"},
      {"clutter_moved", "cluttered and tabletop scenes: the distractors moved between the desired view and the run"},
      {"roi", "ViT methods: ROI mode, match inside the target's tracked box (true/false; scene cluttered or tabletop)"},
      {"roi_tracker", "ROI mode's box tracker: csrt | kcf | mil | flow"},
      {"roi_current_padding", "ROI mode: pad the tracked box by this fraction of its size (0: the reference)"},
      {"roi_detector", "ROI mode's detector for the start and re-detection: builtin"},
      {"clock",
       "fixed | wall | fps:F | camera[:F] (frames at F Hz, default 15; each command acts method_cost after its "
       "computation starts, on a camera that moved meanwhile)"},
      {"method_cost",
       "camera clock: seconds from a computation's start to its result, or measured (its compute time; default)"},
      {"coarse_cost",
       "camera clock, method artvs: the same for a coarse-phase computation (default: method_cost; DINOv3-S bf16 "
       "costs 0.025 s coarse against 0.72 s tiled)"},
      {"loop",
       "camera clock: sync (the law once per method result) | multirate (the method back to back on the newest "
       "frame, its matches carried to every frame by point tracking, the law on every frame; docs/camera-rate.md)"},
      {"track_min_points", "multirate: fewer tracked points drop the set until the next refresh"},
      {"track_fb_error", "multirate: forward-backward error (px) beyond which a tracked point is dropped"},
      {"max_iterations", "iteration cap (multirate: frames)"},
      {"gain", "IBVS gain lambda"},
      {"ema_alpha", "IBVS command smoothing: weight of the new velocity (1: none; the robot's launch file: 0.4)"},
      {"robust_control",
       "IBVS with Tukey weights on the points' errors, outliers lose their pull (true/false; false: the paper; "
       "default true for artvs on the built-in backbones)"},
      {"robust_residual",
       "robust law's weights from: error (the points' error norms, ViSP) | model (residuals of the errors' fit by "
       "the interaction model: a point is an outlier when it disagrees with one camera motion; default model for "
       "artvs on the built-in backbones)"},
      {"matches", "correspondences K per iteration"},
      {"ratio", "Lowe's ratio test threshold (SIFT)"},
      {"align_matches", "pairs per candidate angle in rotation alignment"},
      {"min_matches", "ViT methods: fewer correspondences skip the iteration (zero command)"},
      {"preserve_aspect", "ViT methods: keep the image aspect at the native input, tiles ceil(W/S) x ceil(H/S)"},
      {"phase", "ART-VS: the phase a run starts in: coarse | tiled"},
      {"coarse_fallback_size",
       "ART-VS: side S of the coarse pass once the native one gives no command or has not switched after "
       "coarse_fallback_after iterations (0: off, the paper; default 512 for artvs on the built-in backbones)"},
      {"coarse_fallback_after", "ART-VS: coarse iterations at the native input before the fallback starts"},
      {"tau", "ART-VS phase switch threshold"},
      {"tile_schedule",
       "ART-VS tiled phase: compute only the tiles that fed the last kept matches plus a rotating share (the first "
       "pass: the tiles of the switching coarse matches), a full pass when the kept set degrades (true/false; false: "
       "every tile, the paper)"},
      {"tile_share", "ART-VS tile schedule: the rotating share of the tiles added to a scheduled pass (default 1/6)"},
      {"tile_full_every", "ART-VS tile schedule: a full pass at least every this many passes (default 10)"},
      {"grid", "ART-VS tile grid n (0: from the image size)"},
      {"size", "single-pass input WxH or S of ViT-VS and of the ART-VS coarse phase (default: backbone native)"},
      {"binning", "3x3 descriptor binning (true/false)"},
      {"alignment",
       "rotation alignment settings: paper (quarter turns) | fine (30-degree candidates, consistent score, refined, "
       "512 x 512) | fine-1024 (the same at 1024 x 1024) | fine-1024-rescored (the same, the 3 best candidates "
       "scored again at their refined angles) | fine-1024-rectified (the same, both views rectified to face their "
       "depth's plane first); default fine-1024-rectified for the built-in backbones, paper for "
       "checkpoints"},
      {"align_score", "rotation alignment score: selected | all | consistent"},
      {"align_spacing", "rotation alignment candidate spacing in degrees (90: the paper's four angles)"},
      {"align_refine", "refine the alignment angle from the matches' similarity transform (true/false)"},
      {"align_size", "rotation alignment's input side S (S x S; 0: the single-pass input)"},
      {"align_rescore", "rotation alignment: score the N best candidates again at their refined angles (0: off)"},
      {"align_rectify",
       "rotation alignment: warp both views to face their depth's dominant plane first (true/false; needs depth "
       "and intrinsics; ROI mode scores the crops as they are)"},
      {"match_filter", "ViT methods: filter the single pass's best buddies: none | homography (RANSAC)"},
      {"filter_tolerance", "match_filter's RANSAC tolerance in single-pass patches"},
      {"tiled_filter",
       "ART-VS tiled phase: filter the pooled tile candidates before the K best are kept: none | homography (RANSAC)"},
      {"tiled_filter_tolerance", "tiled_filter's RANSAC tolerance in tile patches"},
      {"refine_matches",
       "ART-VS tiled phase: refine each match to subpixel by normalised cross-correlation (true/false; default true "
       "for the built-in backbones, false for checkpoints)"},
      {"shard", "I/N: run the I-th of N interleaved parts"},
      {"out", "JSONL output file (appends)"},
      {"resume", "skip trials already in the output file under the same label and seed (true/false)"},
      {"trace", "folder for per-iteration CSV traces (errors, command, matches and how many are correct, phase)"},
  };
  return keys;
}

namespace {

bool isKey(const std::string& k) {
  for (const auto& [key, _] : simSettingKeys())
    if (key == k) return true;
  return false;
}

long toInt(const std::string& key, const std::string& v) {
  size_t pos = 0;
  long x = 0;
  try {
    x = std::stol(v, &pos);
  } catch (...) {
    pos = 0;
  }
  if (pos == 0 || pos != v.size()) throw Error("setting '" + key + "': '" + v + "' is not an integer");
  return x;
}

double toDouble(const std::string& key, const std::string& v) {
  size_t pos = 0;
  double x = 0;
  try {
    x = std::stod(v, &pos);
  } catch (...) {
    pos = 0;
  }
  if (pos == 0 || pos != v.size() || !std::isfinite(x))
    throw Error("setting '" + key + "': '" + v + "' is not a number");
  return x;
}

bool toBool(const std::string& key, const std::string& v) {
  if (v == "true" || v == "1" || v == "yes" || v == "on") return true;
  if (v == "false" || v == "0" || v == "no" || v == "off") return false;
  throw Error("setting '" + key + "': '" + v + "' is not true or false");
}

}  // namespace

SimSettings loadSimSettingsYaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw Error("cannot read preset " + path + ": " + e.what());
  }
  SimSettings s;
  if (root.IsNull()) return s;
  if (!root.IsMap()) throw Error("preset " + path + " is not a YAML mapping");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (!isKey(key)) throw Error("preset " + path + ": unknown key '" + key + "'");
    if (!kv.second.IsScalar()) throw Error("preset " + path + ": key '" + key + "' must be a scalar");
    s[key] = kv.second.as<std::string>();
  }
  return s;
}

SimRunConfig simRunConfigFrom(const SimSettings& settings) {
  SimRunConfig c;
  // The method's defaults and the alignment bundle first (they depend on the method and backbone), so that single
  // keys (align_*, refine_matches, ...) adjust them.
  const auto named = [&](const char* key, const std::string& fallback) {
    const auto it = settings.find(key);
    return it == settings.end() ? fallback : it->second;
  };
  c.method.method = named("method", c.method.method);
  c.method.backbone = named("backbone", c.method.backbone);
  applyMethodDefaults(c.method, named("alignment", defaultAlignmentPreset(c.method.backbone)));
  c.trial.ibvs.robust = defaultRobustControl(c.method.method, c.method.backbone);  // method_factory.h
  c.trial.ibvs.robust_residual = defaultRobustResidual(c.method.method, c.method.backbone);
  std::optional<double> method_cost, coarse_cost;  // applied after the clock, whatever the order
  for (const auto& [key, v] : settings) {
    if (key == "alignment") continue;
    if (key == "method") c.method.method = v;
    else if (key == "label") c.label = v;
    else if (key == "backbone") c.method.backbone = v;
    else if (key == "tiled_backbone") c.method.tiled_backbone = v;
    else if (key == "precision") {
      if (v == "f32") c.method.backbone_options.precision = Precision::F32;
      else if (v == "bf16") c.method.backbone_options.precision = Precision::BF16;
      else throw Error("setting 'precision': expected f32 or bf16, got '" + v + "'");
    } else if (key == "pos_interp") {
      try {
        c.method.backbone_options.pos_interp = parsePosInterp(v);
      } catch (const Error&) {
        throw Error("setting 'pos_interp': expected hf, official or align-corners, got '" + v + "'");
      }
    } else if (key == "threads") c.method.backbone_options.threads = static_cast<int>(toInt(key, v));
    else if (key == "trials") c.trials = static_cast<int>(toInt(key, v));
    else if (key == "first") c.first = static_cast<int>(toInt(key, v));
    else if (key == "stride") c.stride = static_cast<int>(toInt(key, v));
    else if (key == "index") c.indices.push_back(static_cast<int>(toInt(key, v)));
    else if (key == "perturb") c.perturb = toBool(key, v);
    else if (key == "resume") c.resume = toBool(key, v);
    else if (key == "overflow") {
      if (v == "wrap") c.perturbation.overflow = Overflow::Wrap;
      else if (v == "clip") c.perturbation.overflow = Overflow::Clip;
      else throw Error("setting 'overflow': expected wrap or clip, got '" + v + "'");
    } else if (key == "seed") c.seed = static_cast<uint64_t>(toInt(key, v));
    else if (key == "poster") c.poster = v;
    else if (key == "scene") c.scene = v;
    else if (key == "clutter_objects") c.clutter.objects = static_cast<int>(toInt(key, v));
    else if (key == "clutter_moved") c.clutter.moved_distractors = toBool(key, v);
    else if (key == "tabletop_category") c.tabletop.category = parseCategory(v);
    else if (key == "tabletop_instance") c.test_instance = static_cast<int>(toInt(key, v));
    else if (key == "tabletop_background") c.tabletop.background = parseBackground(v);
    else if (key == "tabletop_distractors") c.tabletop.distractors = static_cast<int>(toInt(key, v));
    else if (key == "roi") c.method.vit.roi = toBool(key, v);
    else if (key == "roi_tracker") c.roi_tracker = v;
    else if (key == "roi_current_padding") c.method.vit.roi_current_padding = toDouble(key, v);
    else if (key == "roi_detector") c.roi_detector = v;
    else if (key == "clock") c.trial.clock = SimClock::parse(v);
    else if (key == "method_cost") method_cost = SimClock::parseCost(v);
    else if (key == "coarse_cost") coarse_cost = SimClock::parseCost(v);
    else if (key == "max_iterations") c.trial.max_iterations = static_cast<int>(toInt(key, v));
    else if (key == "gain") c.trial.ibvs.gain = toDouble(key, v);
    else if (key == "ema_alpha") c.trial.ibvs.ema_alpha = toDouble(key, v);
    else if (key == "loop") {
      if (v == "sync") c.trial.loop = TrialConfig::Loop::Synchronous;
      else if (v == "multirate") c.trial.loop = TrialConfig::Loop::MultiRate;
      else throw Error("setting 'loop': expected sync or multirate, got '" + v + "'");
    } else if (key == "track_min_points") c.trial.tracking.min_points = static_cast<int>(toInt(key, v));
    else if (key == "track_fb_error") c.trial.tracking.lk.max_fb_error_px = toDouble(key, v);
    else if (key == "robust_control") c.trial.ibvs.robust = toBool(key, v);
    else if (key == "robust_residual") c.trial.ibvs.robust_residual = robustResidualFromName(v);
    else if (key == "matches") c.method.vit.matches = c.method.classical.matches = static_cast<int>(toInt(key, v));
    else if (key == "ratio") c.method.classical.ratio = toDouble(key, v);
    else if (key == "tau") c.method.vit.tau = toDouble(key, v);
    else if (key == "tile_schedule") c.method.vit.tile_schedule = toBool(key, v);
    else if (key == "tile_share") c.method.vit.tile_schedule_params.share = toDouble(key, v);
    else if (key == "tile_full_every") c.method.vit.tile_schedule_params.full_every = static_cast<int>(toInt(key, v));
    else if (key == "grid") c.method.vit.grid = static_cast<int>(toInt(key, v));
    else if (key == "align_matches") c.method.vit.align_matches = static_cast<int>(toInt(key, v));
    else if (key == "min_matches") c.method.vit.min_matches = static_cast<int>(toInt(key, v));
    else if (key == "coarse_fallback_size") c.method.vit.coarse_fallback_size = static_cast<int>(toInt(key, v));
    else if (key == "coarse_fallback_after") c.method.vit.coarse_fallback_after = static_cast<int>(toInt(key, v));
    else if (key == "preserve_aspect") c.method.vit.preserve_aspect = toBool(key, v);
    else if (key == "phase") {
      if (v == "coarse") c.method.vit.phase = Phase::Coarse;
      else if (v == "tiled") c.method.vit.phase = Phase::Tiled;
      else throw Error("setting 'phase': expected coarse or tiled, got '" + v + "'");
    } else if (key == "size") {
      const auto x = v.find('x');
      const int w = static_cast<int>(toInt(key, x == std::string::npos ? v : v.substr(0, x)));
      const int h = x == std::string::npos ? w : static_cast<int>(toInt(key, v.substr(x + 1)));
      if (w <= 0 || h <= 0) throw Error("setting 'size': expected WxH or S with positive sides, got '" + v + "'");
      c.method.vit.size = {w, h};
    } else if (key == "binning") c.method.vit.binning = toBool(key, v) ? Binning::LogHierarchy1 : Binning::None;
    else if (key == "align_score") {
      if (v == "selected") c.method.vit.align_score = AlignmentScore::SelectedPairs;
      else if (v == "all") c.method.vit.align_score = AlignmentScore::AllBestBuddies;
      else if (v == "consistent") c.method.vit.align_score = AlignmentScore::Consistent;
      else throw Error("setting 'align_score': expected selected, all or consistent, got '" + v + "'");
    } else if (key == "align_spacing") c.method.vit.align_spacing = toDouble(key, v);
    else if (key == "align_refine") c.method.vit.align_refine = toBool(key, v);
    else if (key == "align_size") c.method.vit.align_size = static_cast<int>(toInt(key, v));
    else if (key == "align_rescore") c.method.vit.align_rescore = static_cast<int>(toInt(key, v));
    else if (key == "align_rectify") c.method.vit.align_rectify = toBool(key, v);
    else if (key == "filter_tolerance") c.method.vit.filter_tolerance = toDouble(key, v);
    else if (key == "tiled_filter_tolerance") c.method.vit.tiled_filter_tolerance = toDouble(key, v);
    else if (key == "tiled_filter") {
      if (v == "none") c.method.vit.tiled_filter = MatchFilter::None;
      else if (v == "homography") c.method.vit.tiled_filter = MatchFilter::Homography;
      else throw Error("setting 'tiled_filter': expected none or homography, got '" + v + "'");
    } else if (key == "refine_matches") c.method.vit.refine_matches = toBool(key, v);
    else if (key == "match_filter") {
      if (v == "none") c.method.vit.match_filter = MatchFilter::None;
      else if (v == "homography") c.method.vit.match_filter = MatchFilter::Homography;
      else throw Error("setting 'match_filter': expected none or homography, got '" + v + "'");
    } else if (key == "shard") {
      const auto slash = v.find('/');
      if (slash == std::string::npos) throw Error("setting 'shard': expected I/N, got '" + v + "'");
      c.shard_index = static_cast<int>(toInt(key, v.substr(0, slash)));
      c.shard_count = static_cast<int>(toInt(key, v.substr(slash + 1)));
    } else if (key == "out") c.out_path = v;
    else if (key == "trace") {
      c.trace_dir = v;
      c.trial.record_trace = true;
    } else throw Error("unknown setting '" + key + "'");
  }
  if (!settings.count("precision")) c.method.backbone_options.precision = defaultPrecision(c.method);
  if (method_cost) {
    if (c.trial.clock.mode != SimClock::Mode::Camera)
      throw Error("setting 'method_cost' needs the camera clock (clock camera or camera:F)");
    c.trial.clock.cost_s = *method_cost;
  }
  if (coarse_cost) {
    if (c.trial.clock.mode != SimClock::Mode::Camera)
      throw Error("setting 'coarse_cost' needs the camera clock (clock camera or camera:F)");
    if (c.method.method != "artvs") throw Error("setting 'coarse_cost' is for the two-phase method (method artvs)");
    c.trial.clock.coarse_cost_s = *coarse_cost;
  }
  validate(c);
  return c;
}

}  // namespace artvs
