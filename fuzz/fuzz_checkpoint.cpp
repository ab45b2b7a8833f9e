// libFuzzer target for the checkpoint parsers: the input is tried as a safetensors file (every tensor it accepts is
// also converted to float) and as config.json text. Any crash, sanitizer report or non-artvs::Error exception is a bug.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "artvs/core/error.h"
#include "artvs/engine/safetensors.h"
#include "artvs/engine/vit_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const artvs::SafetensorsIndex index = artvs::parseSafetensors(data, size, "fuzz.safetensors");
    std::vector<float> values;
    for (const auto& [name, info] : index.tensors) {
      (void)name;
      values.resize(info.elementCount());
      artvs::convertToFloat(info.dtype, info.bytes, values.size(), values.data());
    }
  } catch (const artvs::Error&) {
  }
  try {
    const artvs::ViTConfig config =
        artvs::parseViTConfig(std::string(reinterpret_cast<const char*>(data), size), "fuzz/config.json");
    (void)config.headDim();
  } catch (const artvs::Error&) {
  }
  return 0;
}
