// artvs detect: the built-in target detector (classical features + a homography, METHOD.md section 7) on one
// frame, or served over the detector protocol (docs/detector-protocol.md) as a stand-in for a user's detector.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/feature_detector.h"
#include "artvs/roi/roi_target.h"
#include "commands.h"

namespace artvs::cli {

namespace {

using nlohmann::json;

struct DetectOptions {
  std::string reference, box, mask, features = "akaze+orb", image, out, mask_out, mask_dir;
  int min_inliers = 12;
  bool serve = false;
};

std::unique_ptr<TargetDetector> makeDetector(const DetectOptions& o) {
  const cv::Mat reference = cv::imread(o.reference, cv::IMREAD_COLOR);
  if (reference.empty()) throw Error("cannot read the reference image " + o.reference);
  cv::Mat mask;
  if (o.box.empty()) {
    mask = cv::imread(o.mask, cv::IMREAD_GRAYSCALE);
    if (mask.empty()) throw Error("cannot read the mask " + o.mask);
  }
  const auto make = [&](auto target) -> std::unique_ptr<TargetDetector> {
    if (o.features == "akaze+orb") return std::make_unique<BuiltinTargetDetector>(reference, target, o.min_inliers);
    FeatureDetectorParams params;
    params.features = targetFeaturesFromName(o.features);
    params.min_inliers = o.min_inliers;
    return std::make_unique<FeatureTargetDetector>(reference, target, params);
  };
  if (!o.box.empty()) return make(parseBox(o.box, "--box"));
  return make(mask);
}

// One detection as the protocol answers it; the mask, when there is one and `mask_path` is given, goes to that file.
json detectionJson(const Detection& d, const std::string& mask_path) {
  json out = {{"box", {d.box.x, d.box.y, d.box.width, d.box.height}}, {"score", d.score}};
  if (!d.mask.empty() && !mask_path.empty()) {
    if (!cv::imwrite(mask_path, d.mask)) throw Error("cannot write the mask " + mask_path);
    out["mask"] = mask_path;
  }
  return out;
}

void detectOnce(const DetectOptions& o) {
  auto detector = makeDetector(o);
  const cv::Mat frame = cv::imread(o.image, cv::IMREAD_COLOR);
  if (frame.empty()) throw Error("cannot read image " + o.image);
  json list = json::array();
  for (const Detection& d : detector->detect(frame, {})) list.push_back(detectionJson(d, o.mask_out));
  const std::string text = json{{"detections", list}}.dump() + "\n";
  if (o.out.empty()) {
    std::cout << text;
    return;
  }
  std::ofstream file(o.out);
  if (!(file << text)) throw Error("cannot write " + o.out);
}

std::string excerpt(const std::string& line) { return line.size() <= 200 ? line : line.substr(0, 200) + "..."; }

// The answer to one request line; never throws for a bad request (the server keeps serving).
json answer(TargetDetector& detector, const std::string& line, const std::string& mask_dir) {
  json request;
  try {
    request = json::parse(line);
  } catch (const json::exception& e) {
    return {{"error", "request is not JSON (" + std::string(e.what()) + "): " + excerpt(line)}};
  }
  if (!request.is_object() || !request.contains("id") || !request["id"].is_number_integer())
    return {{"error", "request has no integer \"id\": " + excerpt(line)}};
  const json id = request["id"];
  try {
    if (!request.contains("image") || !request["image"].is_string()) throw Error("request has no \"image\" file name");
    const std::filesystem::path image = request["image"].get<std::string>();
    std::string prompt;
    if (request.contains("prompt") && request["prompt"].is_string()) prompt = request["prompt"].get<std::string>();
    const cv::Mat frame = cv::imread(image.string(), cv::IMREAD_COLOR);
    if (frame.empty()) throw Error("cannot read image " + image.string());
    const std::filesystem::path dir = mask_dir.empty() ? image.parent_path() : std::filesystem::path(mask_dir);
    json list = json::array();
    for (const Detection& d : detector.detect(frame, prompt)) {
      const std::string stem = image.stem().string() + "-mask-" + std::to_string(list.size()) + ".png";
      list.push_back(detectionJson(d, (dir / stem).string()));
    }
    return {{"id", id}, {"detections", list}};
  } catch (const Error& e) {
    return {{"id", id}, {"error", e.what()}};
  } catch (const cv::Exception& e) {
    return {{"id", id}, {"error", std::string("OpenCV: ") + e.what()}};
  }
}

void serve(const DetectOptions& o) {
  // The protocol owns stdout: it keeps a private copy of it, and whatever else would print there (a library's
  // message) goes to stderr instead.
  std::cout.flush();
  const int protocol_fd = dup(STDOUT_FILENO);
  if (protocol_fd < 0 || dup2(STDERR_FILENO, STDOUT_FILENO) < 0) throw Error("cannot set up stdout for --serve");
  const auto send = [protocol_fd](const json& message) {
    const std::string text = message.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
    for (size_t done = 0; done < text.size();) {
      const ssize_t n = write(protocol_fd, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw Error("cannot write to stdout: the client is gone");
      done += static_cast<size_t>(n);
    }
  };
  auto detector = makeDetector(o);
  spdlog::info("artvs detect --serve: {} on the target of {}", detector->name(), o.reference);
  send({{"ready", true}, {"name", "artvs-" + detector->name()}});
  std::string line;
  while (std::getline(std::cin, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    send(answer(*detector, line, o.mask_dir));
  }
  close(protocol_fd);
}

}  // namespace

void addDetectCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "detect", "The built-in target detector: find the reference's target in a frame, or serve it over the protocol");
  auto o = std::make_shared<DetectOptions>();
  cmd->add_option("--reference", o->reference, "desired (reference) image that shows the target")->required();
  auto* box = cmd->add_option("--box", o->box, "the target in the reference: x,y,w,h in pixels");
  auto* mask = cmd->add_option("--mask", o->mask, "the target in the reference: a mask PNG (non-zero on it)");
  box->excludes(mask);
  cmd->add_option("--features", o->features,
                  "akaze+orb (the built-in detector: AKAZE, then ORB where AKAZE finds nothing) | akaze | orb")
      ->check(CLI::IsMember({"akaze+orb", "akaze", "orb"}));
  cmd->add_option("--min-inliers", o->min_inliers, "homography inliers needed for a detection (default 12)");
  auto* image = cmd->add_option("--image", o->image, "find the target in this frame (one detection as JSON)");
  cmd->add_option("--out", o->out, "with --image: write the JSON here instead of stdout")->needs(image);
  cmd->add_option("--mask-out", o->mask_out, "with --image: write the detection's mask PNG here")->needs(image);
  auto* serve_flag = cmd->add_flag(
      "--serve", o->serve, "serve the detector over the JSON lines protocol on stdin/stdout until end of input");
  cmd->add_option("--mask-dir", o->mask_dir, "with --serve: folder of the mask PNGs (default: the request image's)")
      ->needs(serve_flag);
  image->excludes(serve_flag);
  cmd->callback([o] {
    if (o->box.empty() == o->mask.empty()) throw CLI::ValidationError("detect", "give --box or --mask");
    if (o->image.empty() && !o->serve) throw CLI::ValidationError("detect", "give --image or --serve");
    // stdout carries the JSON: log lines go to stderr.
    spdlog::set_default_logger(spdlog::stderr_color_mt("artvs-detect"));
    if (o->serve) serve(*o);
    else detectOnce(*o);
  });
}

}  // namespace artvs::cli
