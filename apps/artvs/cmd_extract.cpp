// artvs extract: backbone features of one image as a float32 .npy [Hp, Wp, D].
#include <cstdio>

#include <spdlog/spdlog.h>
#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/core/error.h"
#include "artvs/core/npy.h"
#include "artvs/core/timer.h"
#include "artvs/engine/machine_precision.h"
#include "commands.h"

namespace artvs::cli {

namespace {

struct ExtractArgs {
  std::string model, image, out, size;
  BackboneFlags backbone;
};

cv::Size parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') || w <= 0 || h <= 0)
    throw Error("--size must be WIDTHxHEIGHT, e.g. 224x224 (got \"" + text + "\")");
  return {w, h};
}

void runExtract(const ExtractArgs& args) {
  const BackboneOptions options = backboneOptions(args.backbone);
  const cv::Mat image = cv::imread(args.image, cv::IMREAD_COLOR);
  if (image.empty()) throw Error("cannot read image: " + args.image);
  auto backbone = openBackbone(args.model, options);
  const int p = backbone->patchSize();
  cv::Size input = image.size();
  if (!args.size.empty()) {
    input = parseSize(args.size);
  } else if (image.cols % p || image.rows % p) {
    throw Error("image " + args.image + " is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                ", not a multiple of the patch size " + std::to_string(p) + ": pass --size WxH (e.g. --size " +
                std::to_string(backbone->nativeSize()) + "x" + std::to_string(backbone->nativeSize()) + ")");
  }
  const Stopwatch clock;
  const FeatureGrid grid = backbone->extract({image}, input).front();
  spdlog::info("{}: {}x{} input -> {} x {} x {} features in {:.3f} s", backbone->name(), input.width, input.height,
               grid.rows, grid.cols, grid.dim, clock.seconds());
  writeNpy(args.out, {size_t(grid.rows), size_t(grid.cols), size_t(grid.dim)}, grid.data.data());
}

}  // namespace

void addExtractCommand(CLI::App& app) {
  auto args = std::make_shared<ExtractArgs>();
  auto* cmd = app.add_subcommand("extract", "backbone features of one image -> float32 .npy [Hp, Wp, D]");
  cmd->add_option("--model", args->model,
                  "checkpoint folder (config.json + model.safetensors), either file, a model name under "
                  "$ARTVS_WEIGHTS_DIR, or \"builtin\"")
      ->required();
  cmd->add_option("--image", args->image, "input image (any format OpenCV reads)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output .npy file")->required();
  cmd->add_option("--size", args->size, "model input size WxH (multiples of the patch size); default: the image size");
  addBackboneFlags(cmd, args->backbone);
  cmd->callback([args] { runExtract(*args); });
}

void addBackboneFlags(CLI::App* cmd, BackboneFlags& flags) {
  cmd->add_option("--pos-interp", flags.pos_interp,
                  "position-table resize: hf (default), official (DINOv2 torch.hub) or align-corners (C-RADIOv3 "
                  "before June 2025)")
      ->check(CLI::IsMember({"hf", "official", "align-corners"}));
  cmd->add_option("--precision", flags.precision,
                  "f32 or bf16 (default: extract f32; servo bf16 where the CPU has AVX512-BF16 or AMX-BF16, f32 "
                  "elsewhere)")
      ->check(CLI::IsMember({"f32", "bf16"}));
  cmd->add_option("--threads", flags.threads, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
}

BackboneOptions backboneOptions(const BackboneFlags& flags) {
  BackboneOptions options;
  options.threads = flags.threads;
  options.precision = flags.precision == "bf16" ? Precision::BF16 : Precision::F32;
  if (!flags.pos_interp.empty()) options.pos_interp = parsePosInterp(flags.pos_interp);
  return options;
}

void announcePrecision(const MethodConfig& config, bool named) {
  if (!usesVitEngine(config)) return;
  const Precision p = config.backbone_options.precision;
  const std::string why =
      named ? "named by --precision" : "chosen by the machine: " + machinePrecisionReason() + "; --precision overrides";
  std::fprintf(stderr, "precision: %s (%s)\n", precisionName(p), why.c_str());
}

}  // namespace artvs::cli
