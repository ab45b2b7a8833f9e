// The Python module `artvs`: backbones, servoing methods, the IBVS law, the simulator and the report, over the
// library's public headers. numpy arrays come in as cv::Mat headers over their buffers (uint8 H x W x 3 BGR images,
// float32 H x W depth, C-contiguous; anything else is refused, never silently copied) and go out owning the C++
// buffers (feature grids, rendered frames). The GIL is released while the library computes. artvs::Error becomes
// artvs.Error (a RuntimeError) with the library's message.
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/benchmark/report.h"
#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/correspondence.h"
#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/core/memory.h"
#include "artvs/core/random.h"
#include "artvs/core/timer.h"
#include "artvs/engine/vit_options.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/method_factory.h"
#include "artvs/simulation/oracle_method.h"
#include "artvs/simulation/perturbation.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/trial.h"

namespace py = pybind11;

// Correspondences cross the boundary as one opaque object (artvs.Matches), not as a list of Python objects.
PYBIND11_MAKE_OPAQUE(artvs::Correspondences)

namespace artvs::python {

namespace {

// ---------------------------------------------------------------------------------------------------------------
// numpy <-> OpenCV / Eigen

std::string typeName(const py::handle& obj) { return py::str(py::type::handle_of(obj).attr("__name__")); }

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array asArray(const py::handle& obj, const std::string& what, const std::string& expected) {
  if (!py::isinstance<py::array>(obj))
    throw py::type_error(what + " must be a numpy.ndarray (" + expected + "), got " + typeName(obj));
  return py::reinterpret_borrow<py::array>(obj);
}

void requireContiguous(const py::array& a, const std::string& what) {
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(what +
                          " is not C-contiguous (a slice, transposed or Fortran-ordered view): pass "
                          "np.ascontiguousarray(" +
                          what + ")");
}

// A cv::Mat header over an 8-bit BGR image's buffer (no copy): uint8, H x W x 3, C-contiguous, non-empty.
cv::Mat imageView(const py::handle& obj, const std::string& what = "image") {
  const std::string expected = "uint8, H x W x 3, BGR";
  const py::array a = asArray(obj, what, expected);
  if (!py::isinstance<py::array_t<std::uint8_t>>(a))
    throw py::type_error(what + " must have dtype uint8 (8-bit BGR), got " + std::string(py::str(a.dtype())) +
                         "; convert with " + what + ".astype(np.uint8)");
  if (a.ndim() != 3 || a.shape(2) != 3)
    throw py::value_error(what + " must have shape (H, W, 3) (" + expected + "), got shape " + shapeText(a));
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(what + " is empty (shape " + shapeText(a) + ")");
  requireContiguous(a, what);
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_8UC3, const_cast<void*>(a.data()));
}

// A cv::Mat header over a float32 H x W depth map in metres (no copy).
cv::Mat depthView(const py::handle& obj, const std::string& what = "depth") {
  const std::string expected = "float32, H x W, metres";
  const py::array a = asArray(obj, what, expected);
  if (!py::isinstance<py::array_t<float>>(a))
    throw py::type_error(what + " must have dtype float32 (metres), got " + std::string(py::str(a.dtype())) +
                         "; convert with " + what + ".astype(np.float32)");
  if (a.ndim() != 2) throw py::value_error(what + " must have shape (H, W) (" + expected + "), got " + shapeText(a));
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(what + " is empty (shape " + shapeText(a) + ")");
  requireContiguous(a, what);
  if (reinterpret_cast<std::uintptr_t>(a.data()) % alignof(float) != 0)
    throw py::value_error(what + " is not aligned to 4 bytes: pass np.array(" + what + ")");
  return cv::Mat(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), CV_32F, const_cast<void*>(a.data()));
}

// A numpy array that owns `m`'s buffer (the cv::Mat is kept alive by the array's base capsule): no copy.
py::array matToArray(cv::Mat m) {
  if (!m.isContinuous()) m = m.clone();
  auto holder = std::make_unique<cv::Mat>(std::move(m));
  const cv::Mat& mat = *holder;
  py::capsule owner(holder.get(), [](void* p) { delete static_cast<cv::Mat*>(p); });
  holder.release();
  if (mat.type() == CV_8UC3) return py::array_t<std::uint8_t>({mat.rows, mat.cols, 3}, mat.ptr<std::uint8_t>(), owner);
  if (mat.type() == CV_32F) return py::array_t<float>({mat.rows, mat.cols}, mat.ptr<float>(), owner);
  if (mat.type() == CV_8UC1) return py::array_t<std::uint8_t>({mat.rows, mat.cols}, mat.ptr<std::uint8_t>(), owner);
  throw Error("internal: no numpy layout for OpenCV type " + std::to_string(mat.type()));
}

// A float32 [rows, cols, dim] array that takes over the grid's vector (no copy).
py::array gridToArray(FeatureGrid grid) {
  auto data = std::make_unique<std::vector<float>>(std::move(grid.data));
  float* ptr = data->data();
  py::capsule owner(data.get(), [](void* p) { delete static_cast<std::vector<float>*>(p); });
  data.release();
  return py::array_t<float>({grid.rows, grid.cols, grid.dim}, ptr, owner);
}

Pose poseFromArray(const py::handle& obj, const std::string& what = "pose") {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw py::value_error(what + " must be a 4 x 4 homogeneous transform (wMc: world from camera)");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a.at(r, c);
  Pose p = Pose::Identity();
  p.linear() = m.topLeftCorner<3, 3>();
  p.translation() = m.topRightCorner<3, 1>();
  return p;
}

py::array_t<double> poseToArray(const Pose& p) {
  py::array_t<double> a({4, 4});
  auto v = a.mutable_unchecked<2>();
  const Eigen::Matrix4d m = p.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v(r, c) = m(r, c);
  return a;
}

Twist twistFromArray(const py::handle& obj) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!a || a.ndim() != 1 || a.shape(0) != 6)
    throw py::value_error("twist must be 6 numbers (vx, vy, vz [m/s], wx, wy, wz [rad/s])");
  Twist t;
  for (int i = 0; i < 6; ++i) t[i] = a.at(i);
  return t;
}

py::array_t<double> vectorToArray(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) a.mutable_at(i) = v[i];
  return a;
}

std::optional<Pose> optionalPose(const py::object& obj, const std::string& what) {
  if (obj.is_none()) return std::nullopt;
  return poseFromArray(obj, what);
}

// A frame of headers over the caller's arrays; depth (if any) must have the image's size.
// ROI mode: the box (x, y, w, h) and the optional 8-bit target mask a frame carries (Frame::roi).
void roiFrom(Frame& f, const py::object& roi, const py::object& roi_mask) {
  if (!roi.is_none()) {
    const auto b = roi.cast<std::vector<double>>();
    if (b.size() != 4) throw py::value_error("roi must be (x, y, w, h) in pixels");
    f.roi = cv::Rect2d(b[0], b[1], b[2], b[3]);
  }
  if (!roi_mask.is_none()) {
    const auto m = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(roi_mask);
    if (!m || m.ndim() != 2) throw py::value_error("roi_mask must be a 2-D uint8 array (H x W)");
    f.roi_mask = cv::Mat(static_cast<int>(m.shape(0)), static_cast<int>(m.shape(1)), CV_8UC1,
                         const_cast<std::uint8_t*>(m.data()))
                     .clone();
    if (!f.roi) throw py::value_error("roi_mask needs roi (the target's box)");
  }
}

Frame frameFrom(const py::object& image, const py::object& depth, const py::object& ground_truth,
                const py::object& roi = py::none(), const py::object& roi_mask = py::none(),
                const py::object& camera = py::none()) {
  Frame f;
  f.image = imageView(image);
  roiFrom(f, roi, roi_mask);
  if (!depth.is_none()) {
    f.depth = depthView(depth);
    if (f.depth.size() != f.image.size())
      throw py::value_error("depth is " + std::to_string(f.depth.rows) + " x " + std::to_string(f.depth.cols) +
                            " but the image is " + std::to_string(f.image.rows) + " x " + std::to_string(f.image.cols) +
                            " (H x W): they must be the same size");
  }
  f.ground_truth_wMc = optionalPose(ground_truth, "ground_truth");
  if (!camera.is_none()) f.camera = camera.cast<CameraIntrinsics>();
  return f;
}

// ---------------------------------------------------------------------------------------------------------------
// JSON <-> Python

py::object jsonToPython(const nlohmann::json& j) {
  switch (j.type()) {
    case nlohmann::json::value_t::null: return py::none();
    case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
    case nlohmann::json::value_t::number_integer: return py::int_(j.get<std::int64_t>());
    case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
    case nlohmann::json::value_t::string: return py::str(j.get<std::string>());
    case nlohmann::json::value_t::array: {
      py::list l;
      for (const auto& x : j) l.append(jsonToPython(x));
      return l;
    }
    case nlohmann::json::value_t::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = jsonToPython(v);
      return d;
    }
    default: throw Error("internal: JSON value without a Python counterpart");
  }
}

nlohmann::json pythonToJson(const py::handle& obj) {
  if (obj.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(obj)) return obj.cast<bool>();
  if (py::isinstance<py::int_>(obj)) {
    if (py::reinterpret_borrow<py::object>(obj) < py::int_(0)) return obj.cast<std::int64_t>();
    return obj.cast<std::uint64_t>();
  }
  if (py::isinstance<py::float_>(obj)) return obj.cast<double>();
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::isinstance<py::dict>(obj)) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(obj)) {
      if (!py::isinstance<py::str>(k)) throw py::type_error("record keys must be str, got " + typeName(k));
      j[k.cast<std::string>()] = pythonToJson(v);
    }
    return j;
  }
  if (py::isinstance<py::list>(obj) || py::isinstance<py::tuple>(obj)) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& x : obj) j.push_back(pythonToJson(x));
    return j;
  }
  if (py::hasattr(obj, "item")) return pythonToJson(obj.attr("item")());  // numpy scalars
  throw py::type_error("cannot store a " + typeName(obj) + " in a trial record (JSON)");
}

// ---------------------------------------------------------------------------------------------------------------
// Preset settings (the keys of configs/*.yaml and `artvs sim --KEY`) from a Python dict

std::string settingValue(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v);
  if (py::isinstance<py::float_>(v)) return py::repr(v);  // shortest round-trip text
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (key == "size" && (py::isinstance<py::tuple>(v) || py::isinstance<py::list>(v)) && py::len(v) == 2) {
    const py::sequence s = py::reinterpret_borrow<py::sequence>(v);
    return std::string(py::str(s[0])) + "x" + std::string(py::str(s[1]));
  }
  if (py::hasattr(v, "item") && !py::isinstance<py::array>(v)) return settingValue(key, v.attr("item")());
  throw py::type_error("setting '" + key + "' must be a str, int, float or bool, got " + typeName(v));
}

SimSettings settingsFrom(const py::object& settings, const py::kwargs& extra = {}) {
  SimSettings s;
  auto add = [&s](const py::handle& k, const py::handle& v) {
    if (!py::isinstance<py::str>(k)) throw py::type_error("setting names must be str, got " + typeName(k));
    const std::string key = k.cast<std::string>();
    s[key] = settingValue(key, v);
  };
  if (!settings.is_none()) {
    if (!py::isinstance<py::dict>(settings))
      throw py::type_error("settings must be a dict of preset keys (configs/*.yaml), got " + typeName(settings));
    for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(settings)) add(k, v);
  }
  for (const auto& [k, v] : extra) add(k, v);
  return s;
}

// The preset keys that configure a method (the rest belong to the control law or the simulation run).
const std::set<std::string>& methodKeys() {
  static const std::set<std::string> keys = {"method",
                                             "backbone",
                                             "tiled_backbone",
                                             "precision",
                                             "pos_interp",
                                             "threads",
                                             "matches",
                                             "ratio",
                                             "tau",
                                             "grid",
                                             "align_matches",
                                             "min_matches",
                                             "preserve_aspect",
                                             "phase",
                                             "size",
                                             "binning",
                                             "align_score",
                                             "align_spacing",
                                             "align_refine",
                                             "align_size",
                                             "align_rescore",
                                             "align_rectify",
                                             "match_filter",
                                             "filter_tolerance",
                                             "alignment",
                                             "refine_matches",
                                             "coarse_fallback_size",
                                             "coarse_fallback_after",
                                             "roi"};
  return keys;
}

MethodConfig methodConfigFrom(SimSettings s) {
  for (const auto& [key, _] : s)
    if (!methodKeys().count(key)) {
      bool known = false;
      for (const auto& [k, help] : simSettingKeys()) known = known || k == key;
      throw Error(known ? "setting '" + key +
                              "' does not configure a method (it belongs to the control law or the simulation run: "
                              "see IbvsController and run_trial)"
                        : "unknown setting '" + key + "'");
    }
  if (!s.count("method")) s["method"] = MethodConfig{}.method;
  return simRunConfigFrom(s).method;
}

MethodMakers simulatorMakers(const Renderer* renderer) {
  if (!renderer) return {};
  return simulationMethods(renderer->scene(), renderer->camera());
}

// ---------------------------------------------------------------------------------------------------------------
// Methods

struct PyStep {
  Correspondences matches;
  Phase phase = Phase::Coarse;
  int candidates = 0;
  double detect_s = 0, match_s = 0;
  double call_s = 0;  // wall time of ServoMethod::match measured in C++, without the Python call around it
  bool coarse_fallback = false;
};

// With the GIL released, Python threads can reach one library object at the same time; the library allows one
// call at a time per backbone, method and controller. Each backbone the bindings hand out or build methods on has a
// mutex here (kept for the life of the process: a few bytes each), taken for every call that uses it.
std::mutex& backboneMutex(const Backbone* b) {
  static std::mutex registry;
  static std::map<const Backbone*, std::unique_ptr<std::mutex>> mutexes;
  const std::lock_guard<std::mutex> hold(registry);
  auto& m = mutexes[b];
  if (!m) m = std::make_unique<std::mutex>();
  return *m;
}

// Holds a method's own mutex and those of its backbones (deadlock-free: std::lock orders them).
class MethodLock {
 public:
  MethodLock(std::mutex& own, const std::vector<std::mutex*>& backbones) {
    if (backbones.empty()) locks_.emplace_back(own);
    else if (backbones.size() == 1) {
      locks_.emplace_back(own, std::defer_lock);
      locks_.emplace_back(*backbones[0], std::defer_lock);
      std::lock(locks_[0], locks_[1]);
    } else {
      locks_.emplace_back(own, std::defer_lock);
      locks_.emplace_back(*backbones[0], std::defer_lock);
      locks_.emplace_back(*backbones[1], std::defer_lock);
      std::lock(locks_[0], locks_[1], locks_[2]);
    }
  }

 private:
  std::vector<std::unique_lock<std::mutex>> locks_;
};

class PyMethod {
 public:
  PyMethod(std::unique_ptr<ServoMethod> method, const MethodFactory& factory) : method_(std::move(method)) {
    for (const auto& b : {factory.backbone(), factory.tiledBackbone()})
      if (b && (backbones_.empty() || backbones_[0] != &backboneMutex(b.get())))
        backbones_.push_back(&backboneMutex(b.get()));
  }

  std::string name() const { return method_->name(); }

  py::dict describe() const {
    const MethodDescription d = method_->describe();
    py::dict out;
    out["name"] = d.name;
    out["backbones"] = d.backbones;
    out["phase"] = std::string(phaseName(d.phase));
    return out;
  }

  void setDesired(const py::object& image, const py::object& depth, std::uint64_t seed, const py::object& ground_truth,
                  const py::object& roi, const py::object& roi_mask, const py::object& camera) {
    const Frame f = frameFrom(image, depth, ground_truth, roi, roi_mask, camera);
    const py::gil_scoped_release release;
    const MethodLock lock(mutex_, backbones_);
    method_->setDesired(f, seed);
  }

  // One alignment on a frame built from the Python arguments, without the GIL.
  std::optional<RotationAlignment> align(const py::object& image, const py::object& depth,
                                         const py::object& ground_truth, const py::object& roi,
                                         const py::object& camera) {
    const Frame f = frameFrom(image, depth, ground_truth, roi, py::none(), camera);
    const py::gil_scoped_release release;
    const MethodLock lock(mutex_, backbones_);
    return method_->alignRotation(f);
  }

  py::object alignRotation(const py::object& image, const py::object& depth, const py::object& ground_truth,
                           const py::object& roi, const py::object& camera) {
    const std::optional<RotationAlignment> a = align(image, depth, ground_truth, roi, camera);
    return a ? py::object(py::float_(a->angle)) : py::object(py::none());
  }

  // The whole alignment record (as `artvs sim` writes it): the angle, spacing, refinement and every candidate.
  py::object alignment(const py::object& image, const py::object& depth, const py::object& ground_truth,
                       const py::object& roi, const py::object& camera) {
    const std::optional<RotationAlignment> a = align(image, depth, ground_truth, roi, camera);
    if (!a) return py::none();
    py::list candidates;
    for (const RotationCandidate& k : a->candidates) {
      py::dict c;
      c["angle"] = k.angle;
      c["score"] = k.score;
      c["buddies"] = k.buddies;
      c["refined"] = k.refined;
      c["refined_score"] = k.refined_score;
      candidates.append(c);
    }
    py::dict out;
    out["angle"] = a->angle;
    out["spacing"] = a->spacing;
    out["refinement"] = a->refinement;
    out["rectified_tilt"] = a->rectified_tilt;
    out["candidates"] = candidates;
    return out;
  }

  PyStep match(const py::object& image, const py::object& depth, const py::object& ground_truth,
               const py::object& roi) {
    const Frame f = frameFrom(image, depth, ground_truth, roi);
    PyStep out;
    {
      const py::gil_scoped_release release;
      const MethodLock lock(mutex_, backbones_);
      const Stopwatch clock;
      MethodStep step = method_->match(f);
      out.call_s = clock.seconds();
      out.matches = std::move(step.matches);
      out.phase = step.phase;
      out.candidates = step.candidates;
      out.detect_s = step.detect_s;
      out.match_s = step.match_s;
      out.coarse_fallback = step.coarse_fallback;
    }
    return out;
  }

 private:
  std::unique_ptr<ServoMethod> method_;
  std::mutex mutex_;
  std::vector<std::mutex*> backbones_;  // of the backbones it runs
};

// The control law with its own call lock (update changes the smoothing state).
struct PyController {
  IbvsController law;
  std::mutex mutex;
  explicit PyController(const IbvsController& c) : law(c) {}

  IbvsOutput update(const Correspondences& matches, const py::handle& depth) {
    const cv::Mat d = depthView(depth);
    const py::gil_scoped_release release;
    const std::lock_guard<std::mutex> lock(mutex);
    return law.update(matches, d);
  }
};

// ---------------------------------------------------------------------------------------------------------------
// Simulation: one trial of a run configuration through the library's SimTrials (what runSimulation runs), so that
// its record equals that of `artvs sim --index I` apart from the timings (*_s) and peak_rss_mb.

struct TrialOutcome {
  nlohmann::json record;
  TrialResult result;
};

TrialOutcome runOneTrial(const SimRunConfig& given, int index, bool with_trace) {
  SimRunConfig config = given;
  config.indices = {index};
  config.trial.record_trace = with_trace;
  const SimTrials trials(config);
  TrialOutcome out;
  out.result = trials.run(index);
  out.record = trials.record(out.result);
  return out;
}

py::dict traceToPython(const std::vector<IterationTrace>& trace) {
  const auto n = static_cast<py::ssize_t>(trace.size());
  py::array_t<int> iteration(n), matches(n), candidates(n), phase(n), correct(n);
  py::array_t<double> et(n), er(n), mean_px(n), compute(n), command({n, py::ssize_t{6}});
  for (py::ssize_t i = 0; i < n; ++i) {
    const IterationTrace& t = trace[static_cast<size_t>(i)];
    iteration.mutable_at(i) = t.iteration;
    matches.mutable_at(i) = t.matches;
    candidates.mutable_at(i) = t.candidates;
    phase.mutable_at(i) = t.phase;
    correct.mutable_at(i) = t.correct;
    et.mutable_at(i) = t.et_cm;
    er.mutable_at(i) = t.er_deg;
    mean_px.mutable_at(i) = t.mean_px;
    compute.mutable_at(i) = t.compute_s;
    for (int k = 0; k < 6; ++k) command.mutable_at(i, k) = t.command[k];
  }
  py::dict d;
  d["iteration"] = iteration;
  d["et_cm"] = et;
  d["er_deg"] = er;
  d["command"] = command;
  d["matches"] = matches;
  d["candidates"] = candidates;
  d["phase"] = phase;
  d["mean_px"] = mean_px;
  d["compute_s"] = compute;
  d["correct"] = correct;
  return d;
}

SimRunConfig trialConfigFrom(const py::object& settings, const py::kwargs& extra) {
  const SimSettings s = settingsFrom(settings, extra);
  for (const char* key : {"out", "resume", "shard", "trace", "index"})
    if (s.count(key))
      throw Error(std::string("setting '") + key +
                  "' does not apply to run_trial, which runs the one trial given by its index argument in memory "
                  "and returns its record (with_trace=True for the trace); use run_simulation for runs");
  return simRunConfigFrom(s);
}

std::vector<std::string> pathList(const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) return {obj.cast<std::string>()};
  std::vector<std::string> out;
  for (const auto& p : obj) out.push_back(py::str(p));  // str or os.PathLike
  return out;
}

std::vector<nlohmann::json> recordsFrom(const py::handle& obj) {
  // A list of trial records (dicts), or JSONL paths.
  if (py::isinstance<py::str>(obj)) return readTrialRecords({obj.cast<std::string>()});
  std::vector<nlohmann::json> records;
  std::vector<std::string> paths;
  for (const auto& x : obj) {
    if (py::isinstance<py::dict>(x)) records.push_back(pythonToJson(x));
    else if (py::isinstance<py::str>(x) || py::hasattr(x, "__fspath__")) paths.push_back(py::str(x));
    else throw py::type_error("records must be trial records (dict) or JSONL paths, got " + typeName(x));
  }
  if (!paths.empty()) {
    if (!records.empty()) throw py::value_error("pass either trial records or JSONL paths, not both");
    return readTrialRecords(paths);
  }
  return records;
}

cv::Size sizeFrom(const py::object& size, const Backbone& backbone) {
  if (size.is_none()) return {backbone.nativeSize(), backbone.nativeSize()};
  if (py::isinstance<py::int_>(size)) {
    const int s = size.cast<int>();
    return {s, s};
  }
  if ((py::isinstance<py::tuple>(size) || py::isinstance<py::list>(size)) && py::len(size) == 2) {
    const auto t = size.cast<std::pair<int, int>>();
    return {t.first, t.second};
  }
  throw py::type_error("size must be None (native S x S), an int S or a (width, height) pair, got " + typeName(size));
}

Precision precisionFrom(const std::string& text) {
  if (text == "f32") return Precision::F32;
  if (text == "bf16") return Precision::BF16;
  throw py::value_error("precision must be 'f32' or 'bf16', got '" + text + "'");
}

}  // namespace

}  // namespace artvs::python

using namespace artvs;          // NOLINT: the binding code names every library type
using namespace artvs::python;  // NOLINT

PYBIND11_MODULE(artvs, m) {
  m.doc() =
      "ART-VS: visual servoing with ViT features. Images are numpy uint8 H x W x 3 BGR arrays (OpenCV order), depth "
      "float32 H x W in metres, poses 4 x 4 float64 wMc (world from optical camera frame), twists "
      "(vx, vy, vz, wx, wy, wz) in the camera frame. Arrays must be C-contiguous; they are used in place, not "
      "copied. Library errors raise artvs.Error (a RuntimeError) with the library's message.";
  m.attr("__version__") = ARTVS_PYTHON_VERSION;

  // artvs.Error, a RuntimeError; OpenCV's exceptions surface as it too. Created once and never destroyed (a static
  // py::object would be released after the interpreter has gone).
  static PyObject* error = py::exception<Error>(m, "Error", PyExc_RuntimeError).inc_ref().ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      PyErr_SetString(error, e.what());
    } catch (const cv::Exception& e) {
      PyErr_SetString(error, e.what());
    }
  });

  // ----- backbones
  py::class_<Backbone, std::shared_ptr<Backbone>>(m, "Backbone",
                                                  "An image in, a dense grid of patch tokens out (open_backbone).")
      .def_property_readonly("name", &Backbone::name)
      .def_property_readonly("patch_size", &Backbone::patchSize)
      .def_property_readonly("native_size", &Backbone::nativeSize, "the side S the model was trained at")
      .def_property_readonly("token_dim", &Backbone::tokenDim)
      .def(
          "extract",
          [](Backbone& b, const py::object& images, const py::object& size) -> py::object {
            const cv::Size input = sizeFrom(size, b);
            const bool single = py::isinstance<py::array>(images);
            std::vector<py::object> keep;  // holds the arrays whose buffers the headers point into
            std::vector<cv::Mat> mats;
            if (single) {
              keep.push_back(images);
              mats.push_back(imageView(images));
            } else {
              if (!py::isinstance<py::sequence>(images) || py::isinstance<py::str>(images))
                throw py::type_error("images must be a numpy.ndarray or a list of them, got " + typeName(images));
              int k = 0;
              for (const auto& x : images) {
                keep.push_back(py::reinterpret_borrow<py::object>(x));
                mats.push_back(imageView(x, "images[" + std::to_string(k++) + "]"));
              }
            }
            std::vector<FeatureGrid> grids;
            {
              const py::gil_scoped_release release;
              const std::lock_guard<std::mutex> lock(backboneMutex(&b));
              grids = b.extract(mats, input);
            }
            if (single) return gridToArray(std::move(grids.front()));
            py::list out;
            for (auto& g : grids) out.append(gridToArray(std::move(g)));
            return out;
          },
          py::arg("images"), py::arg("size") = py::none(),
          "Patch tokens of one BGR uint8 image (-> float32 [H/p, W/p, D]) or a list of them (-> list). Each image "
          "is resized (antialiased) to `size` unless it has that size: None = native S x S, an int S, or "
          "(width, height), multiples of the patch size.");

  m.def(
      "open_backbone",
      [](const std::string& spec, const std::string& precision, const std::optional<std::string>& pos_interp,
         int threads) {
        BackboneOptions o;
        o.precision = precisionFrom(precision);
        if (pos_interp) o.pos_interp = parsePosInterp(*pos_interp);
        o.threads = threads;
        const py::gil_scoped_release release;
        return std::shared_ptr<Backbone>(openBackbone(spec, o));
      },
      py::arg("spec"), py::arg("precision") = "f32", py::arg("pos_interp") = py::none(), py::arg("threads") = 0,
      "'builtin', 'builtin-centred', or a checkpoint folder (config.json + model.safetensors) or either file. "
      "precision 'f32' | 'bf16'; pos_interp 'hf' | 'official' | 'align-corners' (None: the checkpoint's default); "
      "threads 0 = all cores.");

  // ----- camera and simulated scene (before the functions that take them, for their signatures)
  py::class_<CameraIntrinsics>(m, "Camera", "Pinhole intrinsics in pixels with the image size they belong to.")
      .def(py::init([](double fx, double fy, double cx, double cy, int width, int height) {
             return CameraIntrinsics{fx, fy, cx, cy, width, height};
           }),
           py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width"), py::arg("height"))
      .def_readwrite("fx", &CameraIntrinsics::fx)
      .def_readwrite("fy", &CameraIntrinsics::fy)
      .def_readwrite("cx", &CameraIntrinsics::cx)
      .def_readwrite("cy", &CameraIntrinsics::cy)
      .def_readwrite("width", &CameraIntrinsics::width)
      .def_readwrite("height", &CameraIntrinsics::height)
      .def("__repr__", [](const CameraIntrinsics& k) {
        return py::str("artvs.Camera(fx={}, fy={}, cx={}, cy={}, width={}, height={})")
            .format(k.fx, k.fy, k.cx, k.cy, k.width, k.height)
            .cast<std::string>();
      });

  py::class_<Renderer, std::shared_ptr<Renderer>>(m, "Renderer",
                                                  "The poster scene seen by a pinhole camera: image and depth.")
      .def(py::init([](const std::string& poster, const std::optional<std::uint64_t>& perturbation_seed,
                       const std::string& overflow, const std::optional<CameraIntrinsics>& camera) {
             PerturbationParams params;
             if (overflow == "wrap") params.overflow = Overflow::Wrap;
             else if (overflow == "clip") params.overflow = Overflow::Clip;
             else throw py::value_error("overflow must be 'wrap' or 'clip', got '" + overflow + "'");
             const py::gil_scoped_release release;
             PosterScene scene = loadPosterScene(poster);
             if (perturbation_seed) {
               Rng rng(*perturbation_seed);
               scene.texture = perturbTexture(scene.texture, rng, params);
             }
             return std::make_shared<Renderer>(scene, camera ? *camera : simulationCamera());
           }),
           py::arg("poster") = "", py::arg("perturbation_seed") = py::none(), py::arg("overflow") = "wrap",
           py::arg("camera") = py::none(),
           "poster: image path ('' = the default poster). perturbation_seed: perturb the texture as trial I of "
           "`artvs sim --perturb --seed S` does with perturbation_seed(S, I). camera: default the simulation camera.")
      .def(
          "render",
          [](const Renderer& r, const py::handle& pose) {
            const Pose wMc = poseFromArray(pose);
            RenderedFrame f;
            {
              const py::gil_scoped_release release;
              f = r.render(wMc);
            }
            return py::make_tuple(matToArray(std::move(f.image)), matToArray(std::move(f.depth)));
          },
          py::arg("pose"),
          "(image uint8 H x W x 3 BGR, depth float32 H x W metres, NaN off the ground) seen from wMc (4 x 4)")
      .def_property_readonly("camera", &Renderer::camera)
      .def_property_readonly(
          "texture",
          [](const Renderer& r) {
            py::array a = matToArray(r.scene().texture);  // the renderer's own buffer: read-only
            a.attr("flags").attr("writeable") = false;
            return a;
          },
          "the (possibly perturbed) poster texture, BGR (read-only)");

  // ----- correspondences and method steps
  py::class_<Correspondences>(m, "Matches",
                              "Point correspondences in original-image pixels (current <-> desired), as a method "
                              "returns them and the IBVS law takes them.")
      .def(py::init([](const py::object& current, const py::object& desired, const py::object& score,
                       const py::object& tile) {
             using F = py::array_t<double, py::array::c_style | py::array::forcecast>;
             const F c = F::ensure(current), d = F::ensure(desired);
             if (!c || !d || c.ndim() != 2 || d.ndim() != 2 || c.shape(1) != 2 || d.shape(1) != 2 ||
                 c.shape(0) != d.shape(0))
               throw py::value_error("current and desired must be K x 2 arrays of pixel coordinates (u, v)");
             using I = py::array_t<int, py::array::c_style | py::array::forcecast>;
             const py::ssize_t k = c.shape(0);
             std::optional<F> s;
             std::optional<I> t;
             if (!score.is_none()) {
               s = F::ensure(score);
               if (!*s || s->ndim() != 1 || s->shape(0) != k) throw py::value_error("score must have K entries");
             }
             if (!tile.is_none()) {
               t = I::ensure(tile);
               if (!*t || t->ndim() != 1 || t->shape(0) != k) throw py::value_error("tile must have K entries");
             }
             Correspondences out(static_cast<size_t>(k));
             for (py::ssize_t i = 0; i < k; ++i) {
               Correspondence& x = out[static_cast<size_t>(i)];
               x.current = {c.at(i, 0), c.at(i, 1)};
               x.desired = {d.at(i, 0), d.at(i, 1)};
               if (s) x.score = s->at(i);
               if (t) x.tile = t->at(i);
             }
             return out;
           }),
           py::arg("current"), py::arg("desired"), py::arg("score") = py::none(), py::arg("tile") = py::none())
      .def("__len__", [](const Correspondences& c) { return c.size(); })
      .def_property_readonly(
          "current",
          [](const Correspondences& c) {
            py::array_t<double> a({static_cast<py::ssize_t>(c.size()), py::ssize_t{2}});
            for (size_t i = 0; i < c.size(); ++i)
              a.mutable_at(i, 0) = c[i].current.x(), a.mutable_at(i, 1) = c[i].current.y();
            return a;
          },
          "K x 2 (u, v) in the current image")
      .def_property_readonly(
          "desired",
          [](const Correspondences& c) {
            py::array_t<double> a({static_cast<py::ssize_t>(c.size()), py::ssize_t{2}});
            for (size_t i = 0; i < c.size(); ++i)
              a.mutable_at(i, 0) = c[i].desired.x(), a.mutable_at(i, 1) = c[i].desired.y();
            return a;
          },
          "K x 2 (u, v) in the desired image")
      .def_property_readonly("score",
                             [](const Correspondences& c) {
                               py::array_t<double> a(static_cast<py::ssize_t>(c.size()));
                               for (size_t i = 0; i < c.size(); ++i) a.mutable_at(i) = c[i].score;
                               return a;
                             })
      .def_property_readonly("tile",
                             [](const Correspondences& c) {
                               py::array_t<int> a(static_cast<py::ssize_t>(c.size()));
                               for (size_t i = 0; i < c.size(); ++i) a.mutable_at(i) = c[i].tile;
                               return a;
                             })
      .def("mean_pixel_error", &meanPixelError, "mean distance between current and desired points (e-bar), px")
      .def("__repr__", [](const Correspondences& c) { return "<artvs.Matches K=" + std::to_string(c.size()) + ">"; });

  py::class_<PyStep>(m, "MethodStep", "What one match() call returns.")
      .def_property_readonly(
          "matches", [](const PyStep& s) -> const Correspondences& { return s.matches; },
          py::return_value_policy::reference_internal)
      .def_property_readonly("phase", [](const PyStep& s) { return std::string(phaseName(s.phase)); })
      .def_readonly("candidates", &PyStep::candidates, "matches found before sampling")
      .def_readonly("detect_s", &PyStep::detect_s, "time in the backbone or feature detector")
      .def_readonly("match_s", &PyStep::match_s, "time in matching and sampling")
      .def_readonly("call_s", &PyStep::call_s, "wall time of the C++ match call (no Python around it)")
      .def_readonly("coarse_fallback", &PyStep::coarse_fallback,
                    "ART-VS: this coarse step ran at the fallback input (setting coarse_fallback_size)")
      .def("__repr__", [](const PyStep& s) {
        return "<artvs.MethodStep " + std::string(phaseName(s.phase)) + ", " + std::to_string(s.matches.size()) +
               " matches of " + std::to_string(s.candidates) + ">";
      });

  py::class_<PyMethod>(m, "Method",
                       "A servoing method (make_method): set_desired once, then match each frame. One method per "
                       "thread.")
      .def_property_readonly("name", &PyMethod::name)
      .def("describe", &PyMethod::describe, "{'name', 'backbones', 'phase' (of the next match)}")
      .def("set_desired", &PyMethod::setDesired, py::arg("image"), py::arg("depth") = py::none(), py::arg("seed") = 0,
           py::arg("ground_truth") = py::none(), py::arg("roi") = py::none(), py::arg("roi_mask") = py::none(),
           py::arg("camera") = py::none(),
           "The goal frame; resets the run. Every random draw of the run comes from `seed`. ground_truth (4 x 4 "
           "wMc): the oracle only. ROI mode (settings roi=true): roi = the target's box (x, y, w, h), roi_mask = its "
           "optional uint8 H x W mask. camera (artvs.Camera): the intrinsics, for align_rectify.")
      .def("align_rotation", &PyMethod::alignRotation, py::arg("image"), py::arg("depth") = py::none(),
           py::arg("ground_truth") = py::none(), py::arg("roi") = py::none(), py::arg("camera") = py::none(),
           "The angle a in degrees (the paper's presets: one of 0, 90, 180, 270) to rotate the current image by to "
           "look like the desired one (roll the camera by -a about its optical axis); None when the method does not "
           "align.")
      .def("alignment", &PyMethod::alignment, py::arg("image"), py::arg("depth") = py::none(),
           py::arg("ground_truth") = py::none(), py::arg("roi") = py::none(), py::arg("camera") = py::none(),
           "align_rotation's whole result: a dict with angle, spacing, refinement, rectified_tilt (degrees; -1: not "
           "rectified) and candidates (each: "
           "angle, score, buddies, refined, refined_score; -1 where not scored); None when the method does not align.")
      .def("match", &PyMethod::match, py::arg("image"), py::arg("depth") = py::none(),
           py::arg("ground_truth") = py::none(), py::arg("roi") = py::none(),
           "Correspondences for one servo iteration (a MethodStep). ROI mode: roi = the target's tracked box.");

  py::class_<MethodFactory>(m, "MethodFactory",
                            "Loads a method's backbones once and builds fresh methods from them (one per run).")
      .def(py::init([](const py::object& settings, const Renderer* renderer, const py::kwargs& kw) {
             const MethodConfig config = methodConfigFrom(settingsFrom(settings, kw));
             if (config.method == "oracle" && !renderer)
               throw Error("the oracle needs the simulated scene: pass renderer=artvs.Renderer(...)");
             const py::gil_scoped_release release;
             return std::make_unique<MethodFactory>(config, simulatorMakers(renderer));
           }),
           py::arg("settings") = py::none(), py::arg("renderer") = nullptr)
      .def("make", [](const MethodFactory& f) { return std::make_unique<PyMethod>(f.make(), f); })
      .def_property_readonly("backbone", &MethodFactory::backbone)
      .def_property_readonly("tiled_backbone", &MethodFactory::tiledBackbone);

  m.def(
      "make_method",
      [](const py::object& settings, const Renderer* renderer, const py::kwargs& kw) {
        const MethodConfig config = methodConfigFrom(settingsFrom(settings, kw));
        if (config.method == "oracle" && !renderer)
          throw Error("the oracle needs the simulated scene: pass renderer=artvs.Renderer(...)");
        std::unique_ptr<PyMethod> method;
        {
          const py::gil_scoped_release release;
          const MethodFactory factory(config, simulatorMakers(renderer));
          method = std::make_unique<PyMethod>(factory.make(), factory);
        }
        return method;
      },
      py::arg("settings") = py::none(), py::arg("renderer") = nullptr,
      "A method from preset keys (configs/*.yaml, `artvs sim --KEY`), e.g. {'method': 'artvs', 'backbone': "
      "'builtin'}; keyword arguments add keys. method defaults to 'artvs'; 'oracle' needs renderer=.");

  // ----- control law
  py::class_<IbvsOutput>(m, "IbvsOutput", "One step of the control law.")
      .def_property_readonly(
          "raw", [](const IbvsOutput& o) { return vectorToArray(o.raw); }, "-lambda L+ e before smoothing")
      .def_property_readonly(
          "command", [](const IbvsOutput& o) { return vectorToArray(o.command); },
          "smoothed and clipped camera twist (vx, vy, vz, wx, wy, wz)")
      .def_readonly("used", &IbvsOutput::used)
      .def_readonly("dropped_depth", &IbvsOutput::dropped_depth)
      .def_readonly("rank", &IbvsOutput::rank)
      .def_readonly("smallest_singular_value", &IbvsOutput::smallest_singular_value)
      .def_readonly("outliers", &IbvsOutput::outliers, "robust law: points of zero weight")
      .def_readonly("valid", &IbvsOutput::valid, "False: the iteration was skipped and the command is zero")
      .def_readonly("reason", &IbvsOutput::reason);

  const IbvsParams ibvs_defaults;
  py::class_<PyController>(m, "IbvsController",
                           "The IBVS law (paper eq. 1-2): stateful through its velocity smoothing; one per run.")
      .def(py::init([](const CameraIntrinsics& camera, double gain, double ema_alpha, double clip, double min_depth,
                       double max_depth, int min_points, double pinv_tolerance, bool robust,
                       const std::string& robust_residual) {
             IbvsParams p;
             p.gain = gain;
             p.ema_alpha = ema_alpha;
             p.clip = clip;
             p.min_depth = min_depth;
             p.max_depth = max_depth;
             p.min_points = min_points;
             p.pinv_tolerance = pinv_tolerance;
             p.robust = robust;
             p.robust_residual = robustResidualFromName(robust_residual);
             return std::make_unique<PyController>(IbvsController(camera, p));
           }),
           py::arg("camera"), py::arg("gain") = ibvs_defaults.gain, py::arg("ema_alpha") = ibvs_defaults.ema_alpha,
           py::arg("clip") = ibvs_defaults.clip, py::arg("min_depth") = ibvs_defaults.min_depth,
           py::arg("max_depth") = ibvs_defaults.max_depth, py::arg("min_points") = ibvs_defaults.min_points,
           py::arg("pinv_tolerance") = ibvs_defaults.pinv_tolerance, py::arg("robust") = ibvs_defaults.robust,
           py::arg("robust_residual") = robustResidualName(ibvs_defaults.robust_residual))
      .def("update", &PyController::update, py::arg("matches"), py::arg("depth"),
           "The camera twist from correspondences (Matches) and the current depth map (float32 H x W, metres).")
      .def(
          "update",
          [](PyController& c, const PyStep& step, const py::handle& depth) { return c.update(step.matches, depth); },
          py::arg("step"), py::arg("depth"), "The same from a MethodStep.")
      .def("reset",
           [](PyController& c) {
             const std::lock_guard<std::mutex> lock(c.mutex);
             c.law.reset();
           })
      .def_property_readonly("params", [](const PyController& c) {
        const IbvsParams& p = c.law.params();
        py::dict d;
        d["gain"] = p.gain;
        d["ema_alpha"] = p.ema_alpha;
        d["clip"] = p.clip;
        d["min_depth"] = p.min_depth;
        d["max_depth"] = p.max_depth;
        d["min_points"] = p.min_points;
        d["pinv_tolerance"] = p.pinv_tolerance;
        d["robust"] = p.robust;
        d["robust_residual"] = robustResidualName(p.robust_residual);
        return d;
      });
  m.def(
      "default_robust_residual",
      [](const std::string& method, const std::string& backbone) {
        return std::string(robustResidualName(defaultRobustResidual(method, backbone)));
      },
      py::arg("method"), py::arg("backbone"),
      "what the robust law's weights come from when robust_residual is not named: 'model' for artvs on the built-in "
      "backbones, else 'error'");
  m.def("default_robust_control", &defaultRobustControl, py::arg("method"), py::arg("backbone"),
        "whether the settings layer (artvs sim / servo, presets, ROS) steers this method and backbone with the robust "
        "law when robust_control is not named: true for artvs on the built-in backbones");
  m.def("default_coarse_fallback_size", &defaultCoarseFallbackSize, py::arg("method"), py::arg("backbone"),
        "the coarse fallback side the settings layer gives this method and backbone when coarse_fallback_size is not "
        "named: 512 for artvs on the built-in backbones, 0 (off) otherwise");

  // ----- geometry
  m.def(
      "integrate_body_twist",
      [](const py::handle& pose, const py::handle& twist, double dt) {
        return poseToArray(integrateBodyTwist(poseFromArray(pose), twistFromArray(twist), dt));
      },
      py::arg("pose"), py::arg("twist"), py::arg("dt"), "wMc exp(v dt): a camera pose moved by a body-frame twist");
  m.def(
      "roll_about_optical_axis",
      [](const py::handle& pose, double angle_rad) {
        return poseToArray(rollAboutOpticalAxis(poseFromArray(pose), angle_rad));
      },
      py::arg("pose"), py::arg("angle_rad"), "wMc Rz(angle): the camera rolled about its optical axis");
  m.def(
      "translation_error_cm",
      [](const py::handle& a, const py::handle& b) { return translationErrorCm(poseFromArray(a), poseFromArray(b)); },
      py::arg("a"), py::arg("b"));
  m.def(
      "rotation_error_deg",
      [](const py::handle& a, const py::handle& b) { return rotationErrorDeg(poseFromArray(a), poseFromArray(b)); },
      py::arg("a"), py::arg("b"));
  m.def("judge_converged", &judgeConverged, py::arg("et_cm"), py::arg("er_deg"), py::arg("et0_cm"), py::arg("er0_deg"),
        "the benchmark's success rule");
  m.def(
      "ideal_rotation_deg",
      [](const py::handle& initial, const py::handle& desired) {
        return idealRotationDeg(poseFromArray(initial), poseFromArray(desired));
      },
      py::arg("initial"), py::arg("desired"), "the right rotation-alignment angle (ground truth)");

  // ----- simulator
  m.def("simulation_camera", &simulationCamera, "the simulated 1440 x 1080 camera");
  m.def(
      "desired_pose", [] { return poseToArray(desiredCameraPose()); }, "the goal pose wMc (4 x 4)");
  m.def("default_poster_path", &defaultPosterPath);
  m.def(
      "initial_poses",
      [](int count, unsigned seed) {
        PoseSamplerParams p;
        p.count = count;
        p.seed = seed;
        const std::vector<InitialPose> poses = sampleInitialPoses(p);
        py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t{4}, py::ssize_t{4}});
        for (size_t i = 0; i < poses.size(); ++i) {
          const Eigen::Matrix4d mm = poses[i].wMc.matrix();
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) out.mutable_at(i, r, c) = mm(r, c);
        }
        return out;
      },
      py::arg("count") = 500, py::arg("seed") = 41,
      "The benchmark's N initial poses wMc as an N x 4 x 4 array (the set depends on N, a multiple of 4).");
  m.def("perturbation_seed", &perturbationSeed, py::arg("run_seed"), py::arg("index"),
        "the seed of trial `index`'s texture perturbation under run seed `run_seed`");
  m.def("method_seed", &methodSeed, py::arg("run_seed"), py::arg("index"),
        "the seed trial `index` gives its method's set_desired");

  m.def(
      "run_trial",
      [](const py::object& settings, int index, bool with_trace, const py::kwargs& kw) {
        const SimRunConfig config = trialConfigFrom(settings, kw);
        TrialOutcome out;
        {
          const py::gil_scoped_release release;
          out = runOneTrial(config, index, with_trace);
        }
        py::dict record = jsonToPython(out.record);
        if (with_trace) record["trace"] = traceToPython(out.result.trace);
        return record;
      },
      py::arg("settings"), py::arg("index"), py::arg("with_trace") = false,
      "One simulated trial of the benchmark, set up as `artvs sim --index INDEX` with the same preset keys "
      "(settings dict and/or keyword arguments; method defaults to the oracle as in artvs sim); returns its JSONL "
      "record as a dict (plus 'trace': per-iteration arrays with with_trace=True).");
  m.def(
      "run_simulation",
      [](const py::object& settings, const std::optional<std::vector<int>>& indices, bool progress,
         const py::kwargs& kw) {
        SimRunConfig config = simRunConfigFrom(settingsFrom(settings, kw));
        if (indices) config.indices = *indices;
        config.progress = progress;
        SimRunSummary s;
        {
          const py::gil_scoped_release release;
          s = runSimulation(config);
        }
        py::dict d;
        d["trials"] = s.trials;
        d["converged"] = s.converged;
        d["iterations"] = s.iterations;
        d["compute_s"] = s.compute_s;
        return d;
      },
      py::arg("settings") = py::none(), py::arg("indices") = py::none(), py::arg("progress") = false,
      "`artvs sim` itself: runs the selected trials of a preset (settings dict and/or keyword arguments, e.g. "
      "out='f.jsonl'), writing one JSON line per trial; returns the summary.");
  m.def(
      "select_trial_indices",
      [](const py::object& settings, const py::kwargs& kw) {
        return selectTrialIndices(simRunConfigFrom(settingsFrom(settings, kw)));
      },
      py::arg("settings") = py::none(), "the trial indices a run of these settings visits");
  m.def("load_preset", &loadSimSettingsYaml, py::arg("path"), "a YAML preset (configs/*.yaml) as a dict of str");
  m.def(
      "sim_setting_keys",
      [] {
        py::dict d;
        for (const auto& [k, help] : simSettingKeys()) d[py::str(k)] = help;
        return d;
      },
      "every preset key with its description");

  // ----- report
  m.def(
      "read_records",
      [](const py::handle& paths) {
        const std::vector<nlohmann::json> records = readTrialRecords(pathList(paths));
        py::list out;
        for (const auto& r : records) out.append(jsonToPython(r));
        return out;
      },
      py::arg("paths"), "the trial records of JSONL files (a path or a list of them)");
  m.def(
      "summarise", [](const py::handle& records) { return jsonToPython(reportJson(summarise(recordsFrom(records)))); },
      py::arg("records"), "Table I rows (dicts) from trial records (dicts) or JSONL paths");
  m.def(
      "report",
      [](const py::handle& records, const std::string& format) -> py::object {
        const std::vector<ReportRow> rows = summarise(recordsFrom(records));
        if (format == "markdown") return py::str(reportMarkdown(rows));
        if (format == "csv") return py::str(reportCsv(rows));
        if (format == "json") return jsonToPython(reportJson(rows));
        throw py::value_error("format must be 'markdown', 'csv' or 'json', got '" + format + "'");
      },
      py::arg("records"), py::arg("format") = "markdown",
      "Table I (as `artvs report`) from trial records (dicts) or JSONL paths");
  m.def("wilson_interval", &wilsonInterval, py::arg("k"), py::arg("n"), py::arg("z") = 1.959963984540054,
        "95 % Wilson score interval of k successes out of n");

  // ----- images
  m.def(
      "imread",
      [](const std::string& path) {
        cv::Mat img;
        {
          const py::gil_scoped_release release;
          img = cv::imread(path, cv::IMREAD_COLOR);
        }
        if (img.empty()) throw Error("cannot read image " + path);
        return matToArray(std::move(img));
      },
      py::arg("path"), "an image file as uint8 H x W x 3 BGR (as the CLI reads it)");
  m.def(
      "imwrite",
      [](const std::string& path, const py::handle& image) {
        const cv::Mat img = imageView(image);
        bool ok = false;
        {
          const py::gil_scoped_release release;
          ok = cv::imwrite(path, img);
        }
        if (!ok) throw Error("cannot write image " + path);
      },
      py::arg("path"), py::arg("image"), "a uint8 H x W x 3 BGR image to a file (format from the extension)");
}
