#pragma once
// The precision a ViT backbone computes in when none is named: bf16 where the CPU multiplies bf16 natively
// (AVX512-BF16 or AMX-BF16; a DINOv3-S tiled iteration there costs 0.72 s against 1.34 s in f32, bench_servo_cost),
// f32 elsewhere: on plain AVX-512 oneDNN only emulates bf16, and on AVX2 it has no bf16 matmul at all.
#include <string>

#include "artvs/engine/vit_options.h"

namespace artvs {

struct CpuBf16Features {
  bool avx512_bf16 = false;  // AVX512_BF16 (CPUID 7.1 EAX bit 5) with the OS saving the AVX-512 state
  bool amx_bf16 = false;     // AMX-BF16 (CPUID 7.0 EDX bit 22) with the OS saving the tile state
};

// This CPU's, from cpuid and xgetbv (none on other architectures).
CpuBf16Features cpuBf16Features();

// The decision itself: bf16 when either feature is there.
Precision machinePrecision(const CpuBf16Features& cpu);

// This machine's choice; f32 where oneDNN offers no bf16 matmul despite the flags.
Precision machinePrecision();

const char* precisionName(Precision precision);  // "f32", "bf16"

// Why this machine chose what it chose, for the line a command prints at start: e.g. "the CPU has AVX512-BF16".
std::string machinePrecisionReason();

}  // namespace artvs
