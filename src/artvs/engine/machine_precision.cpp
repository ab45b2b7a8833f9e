#include "artvs/engine/machine_precision.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

#include <cstdint>

#include "artvs/engine/dnnl_linear.h"

namespace artvs {

CpuBf16Features cpuBf16Features() {
  CpuBf16Features f;
#if defined(__x86_64__) || defined(__i386__)
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27))) return f;  // no OSXSAVE: no xgetbv
  uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  const uint64_t xcr0 = (static_cast<uint64_t>(hi) << 32) | lo;
  const bool os_avx512 = (xcr0 & 0xE6) == 0xE6;               // SSE, AVX, opmask, ZMM state
  const bool os_amx = (xcr0 & (3ull << 17)) == (3ull << 17);  // tile config and data
  if (__get_cpuid_count(7, 0, &a, &b, &c, &d)) f.amx_bf16 = os_amx && (d & (1u << 22));
  if (__get_cpuid_count(7, 1, &a, &b, &c, &d)) f.avx512_bf16 = os_avx512 && (a & (1u << 5));
#endif
  return f;
}

Precision machinePrecision(const CpuBf16Features& cpu) {
  return cpu.avx512_bf16 || cpu.amx_bf16 ? Precision::BF16 : Precision::F32;
}

Precision machinePrecision() {
  static const Precision p = [] {
    const Precision wanted = machinePrecision(cpuBf16Features());
    return wanted == Precision::BF16 && !dnnlHasBf16Matmul() ? Precision::F32 : wanted;
  }();
  return p;
}

const char* precisionName(Precision precision) { return precision == Precision::BF16 ? "bf16" : "f32"; }

std::string machinePrecisionReason() {
  const CpuBf16Features f = cpuBf16Features();
  if (f.avx512_bf16 && f.amx_bf16) return "the CPU has AVX512-BF16 and AMX-BF16";
  if (f.avx512_bf16) return "the CPU has AVX512-BF16";
  if (f.amx_bf16) return "the CPU has AMX-BF16";
  return "the CPU has neither AVX512-BF16 nor AMX-BF16";
}

}  // namespace artvs
