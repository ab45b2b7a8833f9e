// artvs servo: one servo step on the user's own images: correspondences, the IBVS twist, and an overlay picture.
#include <cstdio>
#include <iostream>
#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/npy.h"
#include "artvs/live/match_overlay.h"
#include "artvs/roi/external_detector.h"
#include "artvs/roi/roi_box.h"
#include "artvs/roi/roi_target.h"
#include "artvs/roi/roi_tracking.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/method_factory.h"
#include "commands.h"

namespace artvs::cli {

namespace {

cv::Mat readImage(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  if (img.empty()) throw Error("cannot read image " + path);
  return img;
}

// Depth in metres from .npy (float32 H x W, metres), a 16-bit PNG (millimetres, the RealSense convention) or a
// float TIFF/EXR (metres).
cv::Mat readDepth(const std::string& path, cv::Size expected) {
  cv::Mat depth;
  if (path.size() > 4 && path.substr(path.size() - 4) == ".npy") {
    const NpyArray a = readNpy(path);
    if (a.shape.size() != 2) throw Error("depth .npy must be 2-D (H x W), " + path + " is not");
    depth = cv::Mat(static_cast<int>(a.shape[0]), static_cast<int>(a.shape[1]), CV_32F);
    std::copy(a.data.begin(), a.data.end(), depth.ptr<float>());
  } else {
    const cv::Mat raw = cv::imread(path, cv::IMREAD_ANYDEPTH);
    if (raw.empty()) throw Error("cannot read depth image " + path);
    if (raw.type() == CV_16U) raw.convertTo(depth, CV_32F, 1e-3);
    else if (raw.type() == CV_32F) depth = raw;
    else throw Error("depth image " + path + " must be 16-bit (mm) or 32-bit float (m)");
  }
  if (depth.size() != expected)
    throw Error("depth " + path + " is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                " but the current image is " + std::to_string(expected.width) + "x" + std::to_string(expected.height));
  return depth;
}

CameraIntrinsics parseIntrinsics(const std::string& text, cv::Size size) {
  CameraIntrinsics k;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &k.fx, &k.fy, &k.cx, &k.cy, &tail) != 4 || k.fx <= 0 || k.fy <= 0)
    throw Error("--intrinsics must be fx,fy,cx,cy with positive focal lengths, got '" + text + "'");
  k.width = size.width;
  k.height = size.height;
  return k;
}

}  // namespace

void addServoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("servo", "One servo step on your own images: matches, twist and an overlay");
  struct Options {
    std::string desired, current, depth, intrinsics, method = "artvs", backbone = "builtin", tiled_backbone,
                                                     phase = "coarse", out, alignment, roi, roi_mask, current_roi,
                                                     detect_with, prompt, robust_residual;
    std::optional<bool> robust_control;  // unset: the settings layer's default for the method and backbone
    BackboneFlags backbone_flags;
    double gain = 0.1;
    int matches = 24;
    uint64_t seed = 0;
    bool align = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--desired", o->desired, "desired (goal) image")->required();
  cmd->add_option("--current", o->current, "current image")->required();
  cmd->add_option("--depth", o->depth, "current depth: .npy (m), 16-bit PNG (mm) or float TIFF (m)")->required();
  cmd->add_option("--intrinsics", o->intrinsics, "fx,fy,cx,cy of the current camera in pixels")->required();
  cmd->add_option("--method", o->method, "artvs | vitvs | sift | orb | akaze");
  cmd->add_option("--backbone", o->backbone, "builtin, builtin-centred or a checkpoint folder");
  cmd->add_option("--tiled-backbone", o->tiled_backbone,
                  "ART-VS tiled phase only: another backbone (default: --backbone; builtin-centred for builtin)");
  cmd->add_option("--phase", o->phase, "ART-VS phase: coarse | tiled")->check(CLI::IsMember({"coarse", "tiled"}));
  addBackboneFlags(cmd, o->backbone_flags);
  cmd->add_option("--gain", o->gain, "IBVS gain (0.1 on the robot)");
  cmd->add_option("--robust-control", o->robust_control,
                  "IBVS with Tukey weights on the points' errors (true/false; default: true for artvs on "
                  "the built-in backbones, false, the paper's law, otherwise)");
  cmd->add_option(
         "--robust-residual", o->robust_residual,
         "the robust law's weights from: error (the points' error norms, ViSP) | model (residuals of the "
         "errors' fit by the interaction model; default: model for artvs on the built-in backbones, error otherwise)")
      ->check(CLI::IsMember({"error", "model"}));
  cmd->add_option("--matches", o->matches, "correspondences K");
  cmd->add_option("--seed", o->seed, "sampling seed");
  cmd->add_flag("--align", o->align, "also report the in-plane rotation alignment angle");
  cmd->add_option(
         "--alignment", o->alignment,
         "rotation alignment settings: paper | fine | fine-1024 | fine-1024-rescored | fine-1024-rectified (default: "
         "fine-1024-rectified "
         "for the built-in backbones, paper for checkpoints)")
      ->check(CLI::IsMember(artvs::alignmentPresetNames()));
  cmd->add_option("--roi", o->roi, "ROI mode (artvs, vitvs): the target's box x,y,w,h in the desired image");
  cmd->add_option("--roi-mask", o->roi_mask,
                  "ROI mode: the target's mask in the desired image (8-bit PNG, the image's size; its box is --roi's "
                  "default)");
  cmd->add_option("--current-roi", o->current_roi,
                  "ROI mode: the target's box in the current image (default: found by the built-in detector)");
  cmd->add_option("--detect-with", o->detect_with,
                  "ROI mode from a detector process (docs/detector-protocol.md): the program and its arguments, "
                  "split at spaces; it gives the desired target (its mask, else its box) and the current box");
  cmd->add_option("--prompt", o->prompt, "the text prompt for --detect-with (an open-vocabulary model's)");
  cmd->add_option("--out", o->out, "overlay PNG: desired | current with the correspondences");
  cmd->callback([o] {
    if (o->method == "oracle") throw Error("the oracle needs ground truth: use artvs sim");
    const cv::Mat desired = readImage(o->desired), current = readImage(o->current);
    const cv::Mat depth = readDepth(o->depth, current.size());
    const CameraIntrinsics camera = parseIntrinsics(o->intrinsics, current.size());
    MethodConfig mc;
    mc.method = o->method;
    mc.backbone = o->backbone;
    // The settings layer's defaults for the method and backbone, so a step here equals one of artvs sim.
    applyMethodDefaults(mc, o->alignment);
    mc.tiled_backbone = o->tiled_backbone;
    mc.vit.matches = mc.classical.matches = o->matches;
    if (o->phase == "tiled") {
      if (o->method != "artvs") throw Error("--phase tiled needs --method artvs");
      mc.vit.phase = Phase::Tiled;
    }
    mc.backbone_options = backboneOptions(o->backbone_flags);
    const bool precision_named = !o->backbone_flags.precision.empty();
    if (!precision_named) mc.backbone_options.precision = defaultPrecision(mc);
    announcePrecision(mc, precision_named);
    Frame desired_frame(desired, cv::Mat());
    Frame frame(current, depth);
    frame.camera = camera;  // the desired image has no depth here, so align_rectify keeps the views as they are
    if (!o->detect_with.empty()) {
      if (o->method != "artvs" && o->method != "vitvs") throw Error("--detect-with needs --method artvs or vitvs");
      if (!o->roi.empty() || !o->roi_mask.empty() || !o->current_roi.empty())
        throw Error("--detect-with gives the boxes itself: no --roi, --roi-mask or --current-roi with it");
      mc.vit.roi = true;
      ExternalDetectorParams dp;
      dp.argv = splitCommand(o->detect_with);
      TargetSource source;
      source.detector = std::make_shared<ExternalDetector>(dp);
      source.prompt = o->prompt;
      const DesiredTarget target = findDesiredTarget(desired, source);
      desired_frame.roi = target.box;
      desired_frame.roi_mask = target.mask;
      TargetDetector& detector = *target.detector;
      const auto in_current = detector.detect(current, o->prompt);
      if (in_current.empty()) throw Error(detector.name() + " found no target in the current image");
      frame.roi = in_current[chooseDetection(in_current, target.box, current.size())].box;
      std::printf("roi: desired [%.1f, %.1f, %.1f, %.1f], current [%.1f, %.1f, %.1f, %.1f] (%s)\n",
                  desired_frame.roi->x, desired_frame.roi->y, desired_frame.roi->width, desired_frame.roi->height,
                  frame.roi->x, frame.roi->y, frame.roi->width, frame.roi->height, detector.name().c_str());
    } else if (!o->roi.empty() || !o->roi_mask.empty()) {
      if (o->method != "artvs" && o->method != "vitvs") throw Error("--roi needs --method artvs or vitvs");
      mc.vit.roi = true;
      TargetSource source;
      if (!o->roi_mask.empty()) {
        source.mask = cv::imread(o->roi_mask, cv::IMREAD_GRAYSCALE);
        if (source.mask.empty()) throw Error("cannot read ROI mask " + o->roi_mask);
      }
      if (!o->roi.empty()) source.box = parseBox(o->roi, "--roi");
      const DesiredTarget target = findDesiredTarget(desired, source);
      desired_frame.roi = target.box;
      desired_frame.roi_mask = target.mask;
      if (!o->current_roi.empty()) {
        frame.roi = clipBox(parseBox(o->current_roi, "--current-roi"), current.size());
      } else {
        const auto found = target.detector->detect(current, {});
        if (found.empty())
          throw Error("the built-in detector found no target in the current image: give --current-roi");
        frame.roi = found.front().box;
      }
      std::printf("roi: desired [%.1f, %.1f, %.1f, %.1f], current [%.1f, %.1f, %.1f, %.1f]%s\n", desired_frame.roi->x,
                  desired_frame.roi->y, desired_frame.roi->width, desired_frame.roi->height, frame.roi->x, frame.roi->y,
                  frame.roi->width, frame.roi->height, o->current_roi.empty() ? " (detected)" : "");
    } else if (!o->current_roi.empty()) {
      throw Error("--current-roi needs --roi or --roi-mask");
    }
    auto method = makeMethod(mc);
    method->setDesired(desired_frame, o->seed);
    if (o->align) {
      const auto a = method->alignRotation(frame);
      if (a)
        std::cout << "rotation alignment: rotate the image by " << a->angle << " deg, i.e. roll the camera by "
                  << -a->angle << " deg about its optical axis\n";
      else std::cout << "rotation alignment: not used by " << o->method << "\n";
    }
    const MethodStep step = method->match(frame);
    IbvsParams ip;
    ip.gain = o->gain;
    ip.robust = o->robust_control.value_or(defaultRobustControl(o->method, o->backbone));
    ip.robust_residual = o->robust_residual.empty() ? defaultRobustResidual(o->method, o->backbone)
                                                    : robustResidualFromName(o->robust_residual);
    IbvsController control(camera, ip);
    const IbvsOutput out = control.update(step.matches, depth);
    const MethodDescription about = method->describe();
    if (about.backbones.size() == 2)
      std::printf("backbones: %s (coarse), %s (tiles)\n", about.backbones[0].c_str(), about.backbones[1].c_str());
    else if (about.backbones.size() == 1) std::printf("backbone: %s\n", about.backbones[0].c_str());
    std::printf("phase: %s, candidates: %d, correspondences: %zu, used: %d, dropped for depth: %d\n",
                step.phase == Phase::Tiled ? "tiled" : "coarse", step.candidates, step.matches.size(), out.used,
                out.dropped_depth);
    std::printf("mean pixel error: %.2f px\n", meanPixelError(step.matches));
    std::printf("# tile current_u current_v desired_u desired_v score\n");
    for (const auto& m : step.matches)
      std::printf("%d %.2f %.2f %.2f %.2f %.4f\n", m.tile, m.current.x(), m.current.y(), m.desired.x(), m.desired.y(),
                  m.score);
    if (out.valid)
      std::printf("twist (vx vy vz [m/s] wx wy wz [rad/s]): %.6f %.6f %.6f %.6f %.6f %.6f\n", out.command[0],
                  out.command[1], out.command[2], out.command[3], out.command[4], out.command[5]);
    else std::printf("twist: 0 0 0 0 0 0 (iteration skipped: %s)\n", out.reason.c_str());
    if (!o->out.empty() && !cv::imwrite(o->out, drawMatchOverlay(desired, current, step.matches)))
      throw Error("cannot write overlay " + o->out);
  });
}

}  // namespace artvs::cli
