// libFuzzer target: the rosbag2 sqlite3 reader (ros2/src/rosbag2_reader.h) on a .db3 file holding the input (SQLite
// reads files only): corrupt databases must be artvs::Errors, never a crash or a hang.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "artvs/core/error.h"
#include "rosbag2_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("artvs_fuzz_db3_" + std::to_string(getpid()) + ".db3")).string();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    volatile size_t n = artvs::ros2::readDb3(path).size();
    (void)n;
  } catch (const artvs::Error&) {
  }
  std::remove(path.c_str());
  return 0;
}
