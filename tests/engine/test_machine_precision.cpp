// The precision chosen by the machine: a pure function of the CPU's bf16 features.
#include <gtest/gtest.h>

#include <cstdio>

#include "artvs/engine/dnnl_linear.h"
#include "artvs/engine/machine_precision.h"

using namespace artvs;

TEST(MachinePrecision, Bf16WhereTheCpuMultipliesBf16) {
  EXPECT_EQ(machinePrecision(CpuBf16Features{}), Precision::F32);  // AVX2, plain AVX-512, ARM
  EXPECT_EQ(machinePrecision(CpuBf16Features{true, false}), Precision::BF16);
  EXPECT_EQ(machinePrecision(CpuBf16Features{false, true}), Precision::BF16);
  EXPECT_EQ(machinePrecision(CpuBf16Features{true, true}), Precision::BF16);
  EXPECT_STREQ(precisionName(Precision::F32), "f32");
  EXPECT_STREQ(precisionName(Precision::BF16), "bf16");
}

// This machine: the choice follows its flags, and bf16 is chosen only where the engine can run it.
TEST(MachinePrecision, ThisMachinesChoiceFollowsItsFlags) {
  const CpuBf16Features f = cpuBf16Features();
  const Precision p = machinePrecision();
  if (p == Precision::BF16) {
    EXPECT_TRUE(dnnlHasBf16Matmul());
  }
  if (!f.avx512_bf16 && !f.amx_bf16) {
    EXPECT_EQ(p, Precision::F32);
  }
  if (dnnlHasBf16Matmul()) {
    EXPECT_EQ(p, machinePrecision(f));
  }
  EXPECT_FALSE(machinePrecisionReason().empty());
  std::printf("this CPU: avx512_bf16 %d, amx_bf16 %d -> %s (%s)\n", f.avx512_bf16, f.amx_bf16, precisionName(p),
              machinePrecisionReason().c_str());
}
