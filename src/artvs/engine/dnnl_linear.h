#pragma once
// Matrix products through oneDNN's matmul primitive: one CPU engine and stream for the process, Linear layers whose
// weights are packed once into the layout oneDNN prefers (format_tag::any) with bias, GELU or the residual add fused.
#include <map>
#include <memory>
#include <shared_mutex>
#include <tuple>

#include <oneapi/dnnl/dnnl.hpp>

#include "artvs/engine/compute_buffer.h"

namespace artvs {

using DnnlType = dnnl::memory::data_type;

dnnl::engine& dnnlEngine();
dnnl::stream& dnnlStream();
// Whether oneDNN has a bf16 matmul on this CPU (Debian 12's oneDNN 2.7 needs AVX-512; AVX2-only CPUs have none).
bool dnnlHasBf16Matmul();

// y = x W^T + b over `rows` rows, W given as PyTorch [out, in] float32, multiplied in `compute` (f32 or bf16).
class PackedLinear {
 public:
  enum class Epilogue {
    None,      // dst = x W^T + b
    Gelu,      // dst = gelu_erf(x W^T + b)
    AddToDst,  // dst += x W^T + b (the residual connection, in place)
  };
  PackedLinear() = default;
  PackedLinear(const float* weight, const float* bias, int in, int out, DnnlType compute, DnnlType dst,
               Epilogue epilogue);

  // src: [rows, in] of the compute type; dst: [rows, out] of the dst type, both dense row-major. `scratch` is the
  // calling thread's oneDNN scratchpad (grown as needed). Thread-safe: several threads may run at once, each with
  // its own scratch; a row count not prepared yet is prepared on first use.
  void run(const void* src, void* dst, int rows, ComputeBuffer& scratch);
  // Creates the primitive for this row count (run() does it on first use); thread-safe.
  void prepare(int rows) { compiled(rows); }
  int in() const { return in_; }
  int out() const { return out_; }

 private:
  struct Compiled {
    dnnl::matmul matmul;
    dnnl::memory weights;      // packed_ itself unless this row count wanted another layout
    size_t scratch_bytes = 0;  // scratchpad_mode::user: the caller's thread provides it
  };
  dnnl::matmul::primitive_desc describe(int rows, const dnnl::memory::desc& weights_md) const;
  Compiled& compiled(int rows);

  int in_ = 0, out_ = 0;
  DnnlType compute_ = DnnlType::f32, dst_ = DnnlType::f32;
  Epilogue epilogue_ = Epilogue::None;
  dnnl::memory packed_, bias_;
  std::map<int, Compiled> by_rows_;  // entries never move or go: references stay valid while others are added
  // Behind a pointer so that the layer stays movable (a moved-from layer is not used again).
  std::unique_ptr<std::shared_mutex> by_rows_mutex_ = std::make_unique<std::shared_mutex>();
};

// A (batched) product C[b] (+)= A[b] B[b] on strided views (the attention blocks); primitives cached by shape.
struct StridedMatrix {
  dnnl::memory::dims dims, strides;  // {batch, rows, cols} or {rows, cols}, and their element strides
  DnnlType type;
  auto key() const { return std::tie(dims, strides, type); }
};

class BatchMatmulCache {
 public:
  struct Entry {
    dnnl::matmul matmul;
    dnnl::memory::desc a, b, c;
    size_t scratch_bytes = 0;  // the caller provides the scratchpad (oneDNN scratchpad_mode::user)
  };
  // The primitive for these shapes (created once; not thread-safe). accumulate: C += A B (sum post-op).
  const Entry& prepare(const StridedMatrix& a, const StridedMatrix& b, const StridedMatrix& c, bool accumulate);
  // Runs a prepared product on the calling thread's stream; safe to call from several threads at once, each with
  // its own scratchpad of at least entry.scratch_bytes. Inside an OpenMP parallel region oneDNN runs it serially.
  static void execute(const Entry& entry, const void* a, const void* b, void* c, void* scratch);

 private:
  std::map<std::tuple<dnnl::memory::dims, dnnl::memory::dims, DnnlType, dnnl::memory::dims, dnnl::memory::dims,
                      DnnlType, dnnl::memory::dims, dnnl::memory::dims, DnnlType, bool>,
           Entry>
      cache_;
};

}  // namespace artvs
