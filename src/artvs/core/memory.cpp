#include "artvs/core/memory.h"

#include <fstream>
#include <string>

namespace artvs {

namespace {
size_t statusField(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string k = key;
  while (std::getline(in, line)) {
    if (line.rfind(k, 0) == 0) return static_cast<size_t>(std::stoull(line.substr(k.size()))) * 1024;
  }
  return 0;
}
}  // namespace

size_t peakResidentBytes() { return statusField("VmHWM:"); }
size_t currentResidentBytes() { return statusField("VmRSS:"); }
bool resetPeakResident() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  return static_cast<bool>(out);
}

}  // namespace artvs
