#include "artvs/engine/dnnl_linear.h"

#include <algorithm>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "artvs/core/error.h"
#include "artvs/engine/compute_buffer.h"

namespace artvs {

using dnnl::memory;
using Tag = memory::format_tag;

dnnl::engine& dnnlEngine() {
  static dnnl::engine engine(dnnl::engine::kind::cpu, 0);
  return engine;
}

dnnl::stream& dnnlStream() {
  static dnnl::stream stream(dnnlEngine());
  return stream;
}

PackedLinear::PackedLinear(const float* weight, const float* bias, int in, int out, DnnlType compute, DnnlType dst,
                           Epilogue epilogue)
    : in_(in), out_(out), compute_(compute), dst_(dst), epilogue_(epilogue) {
  // oneDNN's weights are logically [in, out]; PyTorch's row-major [out, in] is that matrix in "ba" order.
  const memory::desc plain({in, out}, memory::data_type::f32, Tag::ba);
  const memory::desc any({in, out}, compute, Tag::any);
  // The packed layout is chosen for a representative row count; other counts reuse it when oneDNN accepts it.
  const auto pd = describe(1024, any);
  memory source(plain, dnnlEngine(), const_cast<float*>(weight));
  packed_ = memory(pd.weights_desc(), dnnlEngine());
  dnnl::reorder(source, packed_).execute(dnnlStream(), source, packed_);
  bias_ = memory(memory::desc({1, out}, memory::data_type::f32, Tag::ab), dnnlEngine());
  std::vector<float> zeros;
  if (!bias) zeros.assign(static_cast<size_t>(out), 0.0f);
  const float* b = bias ? bias : zeros.data();
  std::copy(b, b + out, static_cast<float*>(bias_.get_data_handle()));
  dnnlStream().wait();
}

bool dnnlHasBf16Matmul() {
  static const bool has = [] {
    const memory::desc a({16, 16}, DnnlType::bf16, memory::format_tag::ab);
    const memory::desc c({16, 16}, DnnlType::f32, memory::format_tag::ab);
    try {
      dnnl::matmul::primitive_desc(dnnl::matmul::desc(a, a, c), dnnlEngine());
      return true;
    } catch (const dnnl::error&) {
      return false;
    }
  }();
  return has;
}

dnnl::matmul::primitive_desc PackedLinear::describe(int rows, const memory::desc& weights_md) const {
  const memory::desc src({rows, in_}, compute_, Tag::ab);
  const memory::desc dst({rows, out_}, dst_, Tag::ab);
  const memory::desc bias({1, out_}, memory::data_type::f32, Tag::ab);
  dnnl::post_ops ops;
  if (epilogue_ == Epilogue::Gelu) ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_gelu_erf, 0.0f, 0.0f);
  if (epilogue_ == Epilogue::AddToDst) ops.append_sum(1.0f);
  dnnl::primitive_attr attr;
  attr.set_post_ops(ops);
  attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);  // oneDNN's own scratchpad is shared by all threads
  return dnnl::matmul::primitive_desc(dnnl::matmul::desc(src, weights_md, bias, dst), attr, dnnlEngine());
}

PackedLinear::Compiled& PackedLinear::compiled(int rows) {
  {
    const std::shared_lock lock(*by_rows_mutex_);
    const auto it = by_rows_.find(rows);
    if (it != by_rows_.end()) return it->second;
  }
  const std::unique_lock lock(*by_rows_mutex_);
  if (const auto it = by_rows_.find(rows); it != by_rows_.end()) return it->second;  // another thread made it
  Compiled c;
  try {
    const auto pd = describe(rows, packed_.get_desc());
    c.matmul = dnnl::matmul(pd);
    c.weights = packed_;
    c.scratch_bytes = pd.scratchpad_desc().get_size();
  } catch (const dnnl::error&) {
    // This row count wants another packing: derive it once from the packed weights and keep it.
    const auto pd = describe(rows, memory::desc({in_, out_}, compute_, Tag::any));
    c.matmul = dnnl::matmul(pd);
    c.scratch_bytes = pd.scratchpad_desc().get_size();
    if (pd.weights_desc() == packed_.get_desc()) {
      c.weights = packed_;
    } else {
      c.weights = memory(pd.weights_desc(), dnnlEngine());
      dnnl::reorder(packed_, c.weights).execute(dnnlStream(), packed_, c.weights);
    }
  }
  return by_rows_.emplace(rows, std::move(c)).first->second;
}

void PackedLinear::run(const void* src, void* dst, int rows, ComputeBuffer& scratch) {
  if (rows <= 0) return;
  const Compiled& c = compiled(rows);
  // A stream is an execution context, not memory: one per OS thread (oneDNN streams are not shared).
  thread_local dnnl::stream stream(dnnlEngine());
  memory src_mem(memory::desc({rows, in_}, compute_, Tag::ab), dnnlEngine(), const_cast<void*>(src));
  memory dst_mem(memory::desc({rows, out_}, dst_, Tag::ab), dnnlEngine(), dst);
  std::unordered_map<int, memory> args{
      {DNNL_ARG_SRC, src_mem}, {DNNL_ARG_WEIGHTS, c.weights}, {DNNL_ARG_BIAS, bias_}, {DNNL_ARG_DST, dst_mem}};
  if (c.scratch_bytes > 0)
    args.emplace(DNNL_ARG_SCRATCHPAD,
                 memory(memory::desc({static_cast<memory::dim>(c.scratch_bytes)}, memory::data_type::u8, Tag::a),
                        dnnlEngine(), scratch.reserve(c.scratch_bytes)));
  c.matmul.execute(stream, args);
  stream.wait();
}

const BatchMatmulCache::Entry& BatchMatmulCache::prepare(const StridedMatrix& a, const StridedMatrix& b,
                                                         const StridedMatrix& c, bool accumulate) {
  const auto key =
      std::make_tuple(a.dims, a.strides, a.type, b.dims, b.strides, b.type, c.dims, c.strides, c.type, accumulate);
  auto it = cache_.find(key);
  if (it == cache_.end()) {
    Entry e;
    e.a = memory::desc(a.dims, a.type, a.strides);
    e.b = memory::desc(b.dims, b.type, b.strides);
    e.c = memory::desc(c.dims, c.type, c.strides);
    dnnl::primitive_attr attr;
    attr.set_scratchpad_mode(dnnl::scratchpad_mode::user);
    if (accumulate) {
      dnnl::post_ops ops;
      ops.append_sum(1.0f);
      attr.set_post_ops(ops);
    }
    const dnnl::matmul::primitive_desc pd(dnnl::matmul::desc(e.a, e.b, e.c), attr, dnnlEngine());
    e.scratch_bytes = pd.scratchpad_desc().get_size();
    e.matmul = dnnl::matmul(pd);
    it = cache_.emplace(key, std::move(e)).first;
  }
  return it->second;
}

void BatchMatmulCache::execute(const Entry& e, const void* a, const void* b, void* c, void* scratch) {
  // One stream per thread: primitives are immutable and may run concurrently, streams are not shared.
  thread_local dnnl::stream stream(dnnlEngine());
  memory am(e.a, dnnlEngine(), const_cast<void*>(a)), bm(e.b, dnnlEngine(), const_cast<void*>(b)),
      cm(e.c, dnnlEngine(), c);
  std::unordered_map<int, memory> args{{DNNL_ARG_SRC, am}, {DNNL_ARG_WEIGHTS, bm}, {DNNL_ARG_DST, cm}};
  if (e.scratch_bytes > 0)
    args.emplace(DNNL_ARG_SCRATCHPAD, memory(memory::desc({static_cast<memory::dim>(e.scratch_bytes)},
                                                          memory::data_type::u8, memory::format_tag::a),
                                             dnnlEngine(), scratch));
  e.matmul.execute(stream, args);
  stream.wait();
}

}  // namespace artvs
