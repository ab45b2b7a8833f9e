#pragma once
// Process memory figures for the benchmarks and reports.
#include <cstddef>

namespace artvs {

// Peak resident set size of this process so far (VmHWM), in bytes; 0 where /proc is unavailable.
size_t peakResidentBytes();
// Current resident set size (VmRSS), in bytes.
size_t currentResidentBytes();
// Resets the peak counter (writes 5 to /proc/self/clear_refs); returns false where the kernel refuses.
bool resetPeakResident();

}  // namespace artvs
