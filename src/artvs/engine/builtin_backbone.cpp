#include "artvs/engine/builtin_backbone.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {
namespace {

constexpr int kPatch = 16, kNative = 256;
constexpr int kCells = 4, kOrientations = 8, kBlockDim = kCells * kCells * kOrientations;  // 128, as SIFT

// Antialiased resize (METHOD.md section 2): area averaging when shrinking, bicubic when enlarging.
cv::Mat resizeTo(const cv::Mat& image, cv::Size size) {
  if (image.size() == size) return image;
  cv::Mat out;
  const bool shrink = size.width < image.cols || size.height < image.rows;
  cv::resize(image, out, size, 0, 0, shrink ? cv::INTER_AREA : cv::INTER_CUBIC);
  return out;
}

float bilinear(const cv::Mat& m, float x, float y) {
  x = std::clamp(x, 0.0f, static_cast<float>(m.cols - 1));
  y = std::clamp(y, 0.0f, static_cast<float>(m.rows - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, m.cols - 1), y1 = std::min(y0 + 1, m.rows - 1);
  const float ax = x - static_cast<float>(x0), ay = y - static_cast<float>(y0);
  const float* r0 = m.ptr<float>(y0);
  const float* r1 = m.ptr<float>(y1);
  return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
}

// SIFT-style normalisation of one 128-D block: L2, clip at 0.2, L2, then optionally RootSIFT (L1, sqrt), which
// turns Euclidean/cosine comparison into the Hellinger kernel.
void normaliseBlock(float* v, int n, bool root) {
  auto l2 = [&] {
    double s = 0;
    for (int i = 0; i < n; ++i) s += static_cast<double>(v[i]) * v[i];
    const float inv = s > 1e-20 ? static_cast<float>(1.0 / std::sqrt(s)) : 0.0f;
    for (int i = 0; i < n; ++i) v[i] *= inv;
  };
  l2();
  for (int i = 0; i < n; ++i) v[i] = std::min(v[i], 0.2f);
  l2();
  if (!root) return;
  double s = 0;
  for (int i = 0; i < n; ++i) s += std::abs(v[i]);
  const float inv = s > 1e-20 ? static_cast<float>(1.0 / s) : 0.0f;
  for (int i = 0; i < n; ++i) v[i] = std::sqrt(std::max(v[i], 0.0f) * inv);
}

class BuiltinBackbone : public Backbone {
 public:
  BuiltinBackbone(BuiltinBackboneParams params, const BackboneOptions& options)
      : params_(std::move(params)), serial_(options.threads == 1) {
    // Accepted options are honoured or refused: the built-in computes in F32 and has no position embedding.
    if (options.precision != Precision::F32) throw Error("builtin backbone: only F32 precision exists");
    if (options.pos_interp) throw Error("builtin backbone: pos_interp applies to DINOv2 checkpoints only");
    if (options.threads < 0) throw Error("builtin backbone: threads must be >= 0");
    if (params_.scales.empty()) throw Error("builtin backbone: at least one descriptor scale is needed");
    for (const double s : params_.scales)
      if (!(s > 0)) throw Error("builtin backbone: descriptor scales must be positive");
    if (params_.colour_weight < 0) throw Error("builtin backbone: colour_weight must be >= 0");
  }

  std::string name() const override { return "builtin"; }
  int patchSize() const override { return kPatch; }
  int nativeSize() const override { return kNative; }
  int tokenDim() const override {
    return kBlockDim * static_cast<int>(params_.scales.size()) + (params_.colour_weight > 0 ? 3 : 0);
  }

  std::vector<FeatureGrid> extract(const std::vector<cv::Mat>& images, cv::Size input) override {
    if (input.width <= 0 || input.height <= 0 || input.width % kPatch != 0 || input.height % kPatch != 0)
      throw Error("builtin backbone: input size must be positive multiples of 16");
    std::vector<FeatureGrid> out(images.size());
    for (const cv::Mat& img : images)
      if (img.empty() || img.type() != CV_8UC3) throw Error("builtin backbone: images must be 8-bit BGR");
    // Images are independent: one per worker (tiles come in batches of 36). threads = 1 keeps it on the caller.
    const auto work = [&](const cv::Range& r) {
      for (int i = r.start; i < r.end; ++i)
        out[static_cast<size_t>(i)] = describe(resizeTo(images[static_cast<size_t>(i)], input));
    };
    const cv::Range all(0, static_cast<int>(images.size()));
    if (serial_ || images.size() == 1)
      work(all);
    else
      cv::parallel_for_(all, work);
    return out;
  }

 private:
  FeatureGrid describe(const cv::Mat& bgr) const {
    FeatureGrid g(bgr.rows / kPatch, bgr.cols / kPatch, tokenDim());
    cv::Mat gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    for (size_t s = 0; s < params_.scales.size(); ++s) {
      const int offset = static_cast<int>(s) * kBlockDim;
      if (params_.kind == BuiltinDescriptor::Sift)
        siftBlock(gray, params_.scales[s], offset, g);
      else
        orientedGradientBlock(gray, params_.scales[s], offset, g);
    }
    if (params_.colour_weight > 0) colourTerm(bgr, g);
    return g;
  }

  // Dense DAISY-like block: for each of 8 directions o, the half-wave rectified derivative max(0, <grad, o>),
  // smoothed by a Gaussian of the cell size and read at the 4 x 4 cell centres of a window `scale` patches wide.
  void orientedGradientBlock(const cv::Mat& gray, double scale, int offset, FeatureGrid& g) const {
    cv::Mat f, gx, gy;
    gray.convertTo(f, CV_32F, 1.0 / 255.0);
    cv::GaussianBlur(f, f, cv::Size(), 0.8);
    cv::Sobel(f, gx, CV_32F, 1, 0, 3);
    cv::Sobel(f, gy, CV_32F, 0, 1, 3);
    const float cell = static_cast<float>(scale * kPatch / kCells);
    const double sigma = 0.5 * cell;
    for (int o = 0; o < kOrientations; ++o) {
      const double th = 2 * std::numbers::pi * o / kOrientations;
      cv::Mat dir = static_cast<float>(std::cos(th)) * gx + static_cast<float>(std::sin(th)) * gy;
      cv::max(dir, 0.0f, dir);
      cv::GaussianBlur(dir, dir, cv::Size(), sigma, sigma, cv::BORDER_REFLECT);
      for (int r = 0; r < g.rows; ++r)
        for (int c = 0; c < g.cols; ++c) {
          const float cx = (static_cast<float>(c) + 0.5f) * kPatch, cy = (static_cast<float>(r) + 0.5f) * kPatch;
          float* v = g.token(r, c) + offset;
          for (int iy = 0; iy < kCells; ++iy)
            for (int ix = 0; ix < kCells; ++ix)
              v[(iy * kCells + ix) * kOrientations + o] =
                  bilinear(dir, cx + (static_cast<float>(ix) - 1.5f) * cell, cy + (static_cast<float>(iy) - 1.5f) * cell);
        }
    }
    for (int i = 0; i < g.count(); ++i) normaliseBlock(g.data.data() + static_cast<size_t>(i) * g.dim + offset, kBlockDim, params_.root);
  }

  // Upright SIFT at every patch centre. OpenCV's SIFT window is about 6 keypoint sizes wide (4 x 4 cells of
  // 3 sigma, sigma = size / 2), hence size = window / 6.
  void siftBlock(const cv::Mat& gray, double scale, int offset, FeatureGrid& g) const {
    std::vector<cv::KeyPoint> kps;
    const float size = static_cast<float>(scale * kPatch / 6.0);
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c)
        kps.emplace_back(cv::Point2f((static_cast<float>(c) + 0.5f) * kPatch, (static_cast<float>(r) + 0.5f) * kPatch), size, 0.0f);
    const size_t expected = kps.size();
    cv::Mat desc;
    cv::SIFT::create()->compute(gray, kps, desc);  // one instance per call: extract may run on several threads
    if (kps.size() != expected || desc.rows != static_cast<int>(expected) || desc.cols != kBlockDim)
      throw Error("builtin backbone: SIFT dropped dense keypoints");
    for (int i = 0; i < g.count(); ++i) {
      float* v = g.data.data() + static_cast<size_t>(i) * g.dim + offset;
      std::copy(desc.ptr<float>(i), desc.ptr<float>(i) + kBlockDim, v);
      normaliseBlock(v, kBlockDim, params_.root);
    }
  }

  // Mean CIE Lab colour of each patch, L / 100 and a, b / 128, times the weight.
  void colourTerm(const cv::Mat& bgr, FeatureGrid& g) const {
    cv::Mat f, lab, small;
    bgr.convertTo(f, CV_32F, 1.0 / 255.0);
    cv::cvtColor(f, lab, cv::COLOR_BGR2Lab);
    cv::resize(lab, small, cv::Size(g.cols, g.rows), 0, 0, cv::INTER_AREA);
    const float w = static_cast<float>(params_.colour_weight);
    const int at = g.dim - 3;
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c) {
        const cv::Vec3f p = small.at<cv::Vec3f>(r, c);
        float* v = g.token(r, c) + at;
        v[0] = w * p[0] / 100.0f;
        v[1] = w * p[1] / 128.0f;
        v[2] = w * p[2] / 128.0f;
      }
  }

  BuiltinBackboneParams params_;
  bool serial_ = false;
};

}  // namespace

std::unique_ptr<Backbone> makeBuiltinBackbone(const BackboneOptions& options) {
  return makeBuiltinBackbone(BuiltinBackboneParams{}, options);
}

std::unique_ptr<Backbone> makeBuiltinBackbone(const BuiltinBackboneParams& params, const BackboneOptions& options) {
  return std::make_unique<BuiltinBackbone>(params, options);
}

}  // namespace artvs
