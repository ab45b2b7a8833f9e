#include "artvs/backbone/builtin_backbone.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/image_resize.h"

namespace artvs {
namespace {

constexpr int kPatch = 16, kNative = 256;
constexpr int kCells = 4, kOrientations = 8, kBlockDim = kCells * kCells * kOrientations;  // 128, as SIFT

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

// Sum over n floats with 8 independent partial sums, so the compiler vectorises it (n = 128 here).
template <class F>
float sum8(const float* v, int n, F f) {
  float acc[8] = {};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += f(v[i + j]);
  for (; i < n; ++i) acc[0] += f(v[i]);
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// SIFT-style normalisation of one 128-D block: L2, clip at 0.2, L2, then optionally RootSIFT (L1, sqrt), which
// turns Euclidean/cosine comparison into the Hellinger kernel.
void normaliseSift(float* v, int n, bool root) {
  auto l2 = [&] {
    const float s = sum8(v, n, [](float x) { return x * x; });
    const float inv = s > 1e-20f ? 1.0f / std::sqrt(s) : 0.0f;
    for (int i = 0; i < n; ++i) v[i] *= inv;
  };
  l2();
  for (int i = 0; i < n; ++i) v[i] = std::min(v[i], 0.2f);
  l2();
  if (!root) return;
  const float s = sum8(v, n, [](float x) { return std::abs(x); });
  const float inv = s > 1e-20f ? 1.0f / s : 0.0f;
  for (int i = 0; i < n; ++i) v[i] = std::sqrt(std::max(v[i], 0.0f) * inv);
}

// Subtracts each cell's mean over its 8 orientations, then L2-normalises the block. An isotropic histogram (image
// noise, erased areas filled with noise) becomes near zero instead of the same near-uniform vector everywhere, so
// noise patches stop matching each other with cosines close to 1.
void centreCells(float* v, int n) {
  for (int cell = 0; cell + kOrientations <= n; cell += kOrientations) {
    float mean = 0;
    for (int o = 0; o < kOrientations; ++o) mean += v[cell + o];
    mean /= kOrientations;
    for (int o = 0; o < kOrientations; ++o) v[cell + o] -= mean;
  }
  const float s = sum8(v, n, [](float x) { return x * x; });
  const float inv = s > 1e-20f ? 1.0f / std::sqrt(s) : 0.0f;
  for (int i = 0; i < n; ++i) v[i] *= inv;
}

void normaliseBlock(float* v, int n, bool root, bool centre) {
  normaliseSift(v, n, root);
  if (centre) centreCells(v, n);
}

// Where one axis of the descriptor grid reads the blurred channel maps: for every (token, cell) the two pixels of
// the bilinear read (same clamping and float arithmetic as bilinear()) as slots into the distinct pixels needed.
struct AxisPlan {
  std::vector<int> pixels;  // distinct pixel indices whose blurred values are needed
  std::vector<int> s0, s1;  // per token * kCells + cell: slots of the two bilinear taps
  std::vector<float> a;     // weight of s1
};

AxisPlan planAxis(int tokens, int len, float cell) {
  AxisPlan p;
  std::vector<int> slot(static_cast<size_t>(len), -1);
  const auto slotOf = [&](int x) {
    int& s = slot[static_cast<size_t>(x)];
    if (s < 0) {
      s = static_cast<int>(p.pixels.size());
      p.pixels.push_back(x);
    }
    return s;
  };
  for (int t = 0; t < tokens; ++t)
    for (int k = 0; k < kCells; ++k) {
      const float c = (static_cast<float>(t) + 0.5f) * kPatch;
      const float x = std::clamp(c + (static_cast<float>(k) - 1.5f) * cell, 0.0f, static_cast<float>(len - 1));
      const int x0 = static_cast<int>(x), x1 = std::min(x0 + 1, len - 1);
      const float ax = x - static_cast<float>(x0);
      p.s0.push_back(slotOf(x0));
      p.s1.push_back(ax > 0 ? slotOf(x1) : p.s0.back());  // integer positions (scales 4, 8) need one pixel only
      p.a.push_back(ax);
    }
  return p;
}

// The 8 rectified directional derivatives of the pre-smoothed image, interleaved (rows x cols x 8) so that the
// blur passes below work on long contiguous runs and a cell's histogram is 8 adjacent floats.
// Scratch of one worker of extract(): kept by the backbone across calls (at 1440 x 1072 the maps alone are 49 MB, too
// much to map afresh every frame), one per image chunk that may run at the same time.
struct DescribeScratch {
  cv::Mat gray, f, gx, gy;
  std::vector<float> maps, vert, blurred;
  size_t bytes() const {
    size_t total = 0;
    for (const cv::Mat* m : {&gray, &f, &gx, &gy}) total += m->total() * m->elemSize();
    for (const std::vector<float>* v : {&maps, &vert, &blurred}) total += v->capacity() * sizeof(float);
    return total;
  }
};

void orientedMaps(const cv::Mat& gray, DescribeScratch& scratch) {
  std::vector<float>& maps = scratch.maps;
  // Per-worker scratch: fresh 256 KB images per call cost more in page faults than the arithmetic they hold.
  cv::Mat &f = scratch.f, &gx = scratch.gx, &gy = scratch.gy;
  gray.convertTo(f, CV_32F, 1.0 / 255.0);
  cv::GaussianBlur(f, f, cv::Size(), 0.8);
  cv::Sobel(f, gx, CV_32F, 1, 0, 3);
  cv::Sobel(f, gy, CV_32F, 0, 1, 3);
  float cs[kOrientations], sn[kOrientations];
  for (int o = 0; o < kOrientations; ++o) {
    const double th = 2 * std::numbers::pi * o / kOrientations;
    cs[o] = static_cast<float>(std::cos(th));
    sn[o] = static_cast<float>(std::sin(th));
  }
  maps.resize(static_cast<size_t>(gray.rows) * static_cast<size_t>(gray.cols) * kOrientations);
  for (int y = 0; y < gray.rows; ++y) {
    const float* px = gx.ptr<float>(y);
    const float* py = gy.ptr<float>(y);
    float* m = maps.data() + static_cast<size_t>(y) * static_cast<size_t>(gray.cols) * kOrientations;
    for (int x = 0; x < gray.cols; ++x)
      for (int o = 0; o < kOrientations; ++o) m[x * kOrientations + o] = std::max(cs[o] * px[x] + sn[o] * py[x], 0.0f);
  }
}

// Fast oriented-gradient block. The reference blurs every full channel map with a Gaussian of sigma = cell / 2
// (65 or 129 taps) but reads it only at the cell centres, a sparse grid (~18 x 18 points for 256 x 256); so the
// separable blur is evaluated at just those rows (vertical pass, full width) and then those columns. Same kernel
// (cv::getGaussianKernel, as cv::GaussianBlur uses for float) and BORDER_REFLECT: equal up to float rounding.
void sparseOrientedBlock(DescribeScratch& scratch, int rows, int cols, double scale, int offset, bool root, bool centre,
                         FeatureGrid& g) {
  const std::vector<float>& maps = scratch.maps;
  const float cell = static_cast<float>(scale * kPatch / kCells);
  const double sigma = 0.5 * cell;
  const int ksize = cvRound(sigma * 8 + 1) | 1, radius = ksize / 2;
  const cv::Mat kmat = cv::getGaussianKernel(ksize, sigma, CV_32F);
  const float* k = kmat.ptr<float>();
  const AxisPlan py = planAxis(g.rows, rows, cell), px = planAxis(g.cols, cols, cell);
  const size_t width = static_cast<size_t>(cols) * kOrientations;

  // Vertical pass at the needed rows, full width (long contiguous runs); the kernel is symmetric, so mirrored taps
  // share one multiply. (Register-blocked column strips were tried: slower, the strided row reads miss the cache.)
  std::vector<float>& vert = scratch.vert;
  vert.resize(py.pixels.size() * width);
  const auto row = [&](int y) {
    return maps.data() + static_cast<size_t>(cv::borderInterpolate(y, rows, cv::BORDER_REFLECT)) * width;
  };
  for (size_t sy = 0; sy < py.pixels.size(); ++sy) {
    float* out = vert.data() + sy * width;
    const int y = py.pixels[sy];
    const float* mid = row(y);
    for (size_t i = 0; i < width; ++i) out[i] = k[radius] * mid[i];
    for (int t = 0; t < radius; ++t) {
      const float* lo = row(y - radius + t);
      const float* hi = row(y + radius - t);
      const float w = k[t];
      for (size_t i = 0; i < width; ++i) out[i] += w * (lo[i] + hi[i]);
    }
  }

  // Horizontal pass at the needed columns: blurred[sy][sx][o].
  const size_t nx = px.pixels.size();
  std::vector<float>& blurred = scratch.blurred;
  blurred.resize(py.pixels.size() * nx * kOrientations);
  std::vector<int> taps(static_cast<size_t>(ksize));
  for (size_t sx = 0; sx < nx; ++sx) {
    for (int t = 0; t < ksize; ++t)
      taps[static_cast<size_t>(t)] =
          cv::borderInterpolate(px.pixels[sx] - radius + t, cols, cv::BORDER_REFLECT) * kOrientations;
    for (size_t sy = 0; sy < py.pixels.size(); ++sy) {
      const float* in = vert.data() + sy * width;
      float acc[kOrientations] = {};
      for (int t = 0; t < ksize; ++t) {
        const float* v = in + taps[static_cast<size_t>(t)];
        for (int o = 0; o < kOrientations; ++o) acc[o] += k[t] * v[o];
      }
      std::copy(acc, acc + kOrientations, blurred.data() + (sy * nx + sx) * kOrientations);
    }
  }

  // Bilinear gather of the 4 x 4 cells of every token, then the SIFT/RootSIFT normalisation.
  const auto at = [&](int sy, int sx) {
    return blurred.data() + (static_cast<size_t>(sy) * nx + static_cast<size_t>(sx)) * kOrientations;
  };
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      float* v = g.token(r, c) + offset;
      for (int iy = 0; iy < kCells; ++iy) {
        const size_t j = static_cast<size_t>(r * kCells + iy);
        const float ay = py.a[j];
        for (int ix = 0; ix < kCells; ++ix) {
          const size_t i = static_cast<size_t>(c * kCells + ix);
          const float ax = px.a[i];
          const float* p00 = at(py.s0[j], px.s0[i]);
          const float* p01 = at(py.s0[j], px.s1[i]);
          const float* p10 = at(py.s1[j], px.s0[i]);
          const float* p11 = at(py.s1[j], px.s1[i]);
          float* h = v + (iy * kCells + ix) * kOrientations;
          for (int o = 0; o < kOrientations; ++o)
            h[o] = (1 - ay) * ((1 - ax) * p00[o] + ax * p01[o]) + ay * ((1 - ax) * p10[o] + ax * p11[o]);
        }
      }
      normaliseBlock(v, kBlockDim, root, centre);
    }
}

class BuiltinBackbone : public Backbone {
 public:
  BuiltinBackbone(BuiltinBackboneParams params, const BackboneOptions& options)
      : params_(std::move(params)), serial_(options.threads == 1) {
    // Accepted options are honoured or refused: the built-in computes in F32 and has no position embedding.
    if (options.precision != Precision::F32) throw Error("builtin backbone: only F32 precision exists");
    if (options.pos_interp)
      throw Error(
          "builtin backbone: pos_interp applies to ViT checkpoints with a position table (DINOv2, C-RADIOv3) only");
    if (options.threads < 0) throw Error("builtin backbone: threads must be >= 0");
    if (params_.scales.empty()) throw Error("builtin backbone: at least one descriptor scale is needed");
    for (const double s : params_.scales)
      if (!(s > 0)) throw Error("builtin backbone: descriptor scales must be positive");
    if (params_.colour_weight < 0) throw Error("builtin backbone: colour_weight must be >= 0");
  }

  std::string name() const override { return params_.centre_cells ? "builtin-centred" : "builtin"; }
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
    // Images are independent: split into chunks, one scratch each, run by OpenCV's workers (tiles come in batches
    // of 36). threads = 1 keeps it on the caller.
    const int n = static_cast<int>(images.size());
    const int chunks = serial_ ? 1 : std::clamp(cv::getNumThreads(), 1, n);
    std::vector<DescribeScratch>& scratch = *scratch_;
    if (scratch.size() < static_cast<size_t>(chunks)) scratch.resize(static_cast<size_t>(chunks));
    const auto work = [&](const cv::Range& r) {
      for (int c = r.start; c < r.end; ++c)
        for (int i = n * c / chunks; i < n * (c + 1) / chunks; ++i)
          out[static_cast<size_t>(i)] =
              describe(resizeAntialiased(images[static_cast<size_t>(i)], input), scratch[static_cast<size_t>(c)]);
    };
    if (chunks == 1) work(cv::Range(0, 1));
    else cv::parallel_for_(cv::Range(0, chunks), work, chunks);
    return out;
  }

  bool shareWorkspaceWith(Backbone& other) override {
    auto* builtin = dynamic_cast<BuiltinBackbone*>(&other);
    if (!builtin) return false;
    scratch_ = builtin->scratch_;
    return true;
  }

  size_t workspaceBytes() const override {
    size_t total = 0;
    for (const DescribeScratch& s : *scratch_) total += s.bytes();
    return total;
  }

 private:
  FeatureGrid describe(const cv::Mat& bgr, DescribeScratch& scratch) const {
    FeatureGrid g(bgr.rows / kPatch, bgr.cols / kPatch, tokenDim());
    cv::Mat& gray = scratch.gray;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    const bool fast = params_.kind == BuiltinDescriptor::OrientedGradients && !params_.reference;
    if (fast) orientedMaps(gray, scratch);  // shared by all scales
    for (size_t s = 0; s < params_.scales.size(); ++s) {
      const int offset = static_cast<int>(s) * kBlockDim;
      if (params_.kind == BuiltinDescriptor::Sift) siftBlock(gray, params_.scales[s], offset, g);
      else if (fast)
        sparseOrientedBlock(scratch, gray.rows, gray.cols, params_.scales[s], offset, params_.root,
                            params_.centre_cells, g);
      else orientedGradientBlock(gray, params_.scales[s], offset, g);
    }
    if (params_.colour_weight > 0) colourTerm(bgr, g);
    return g;
  }

  // Reference dense DAISY-like block (params.reference): for each of 8 directions o, the half-wave rectified derivative
  // max(0, <grad, o>), smoothed by a Gaussian of the cell size and read at the 4 x 4 cell centres of a window `scale`
  // patches wide.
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
              v[(iy * kCells + ix) * kOrientations + o] = bilinear(dir, cx + (static_cast<float>(ix) - 1.5f) * cell,
                                                                   cy + (static_cast<float>(iy) - 1.5f) * cell);
        }
    }
    for (int i = 0; i < g.count(); ++i)
      normaliseBlock(g.data.data() + static_cast<size_t>(i) * g.dim + offset, kBlockDim, params_.root,
                     params_.centre_cells);
  }

  // Upright SIFT at every patch centre. OpenCV's SIFT window is about 6 keypoint sizes wide (4 x 4 cells of
  // 3 sigma, sigma = size / 2), hence size = window / 6.
  void siftBlock(const cv::Mat& gray, double scale, int offset, FeatureGrid& g) const {
    std::vector<cv::KeyPoint> kps;
    const float size = static_cast<float>(scale * kPatch / 6.0);
    for (int r = 0; r < g.rows; ++r)
      for (int c = 0; c < g.cols; ++c)
        kps.emplace_back(cv::Point2f((static_cast<float>(c) + 0.5f) * kPatch, (static_cast<float>(r) + 0.5f) * kPatch),
                         size, 0.0f);
    const size_t expected = kps.size();
    cv::Mat desc;
    cv::SIFT::create()->compute(gray, kps, desc);  // one instance per call: extract may run on several threads
    if (kps.size() != expected || desc.rows != static_cast<int>(expected) || desc.cols != kBlockDim)
      throw Error("builtin backbone: SIFT dropped dense keypoints");
    for (int i = 0; i < g.count(); ++i) {
      float* v = g.data.data() + static_cast<size_t>(i) * g.dim + offset;
      std::copy(desc.ptr<float>(i), desc.ptr<float>(i) + kBlockDim, v);
      normaliseBlock(v, kBlockDim, params_.root, params_.centre_cells);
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
  // One per chunk of concurrent images, grown to the largest input seen; shared with another built-in backbone
  // that never runs at the same time (shareWorkspaceWith).
  std::shared_ptr<std::vector<DescribeScratch>> scratch_ = std::make_shared<std::vector<DescribeScratch>>();
};

}  // namespace

std::unique_ptr<Backbone> makeBuiltinBackbone(const BackboneOptions& options) {
  return makeBuiltinBackbone(BuiltinBackboneParams{}, options);
}

std::unique_ptr<Backbone> makeBuiltinBackbone(const BuiltinBackboneParams& params, const BackboneOptions& options) {
  return std::make_unique<BuiltinBackbone>(params, options);
}

}  // namespace artvs
