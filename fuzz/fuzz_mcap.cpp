// libFuzzer target: the MCAP parser of the rosbag2 replay (ros2/src/rosbag2_reader.h) on bytes in memory: a
// corrupt recording must be an artvs::Error, never a crash, a hang or a read outside the input.
#include <cstddef>
#include <cstdint>

#include "artvs/core/error.h"
#include "rosbag2_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    volatile size_t n = artvs::ros2::readMcap(data, size, "fuzz input").size();
    (void)n;
  } catch (const artvs::Error&) {
  }
  return 0;
}
