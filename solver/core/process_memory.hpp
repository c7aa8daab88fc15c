// The process's resident memory, for benchmarks and run logs (Linux /proc; elsewhere 0).
#pragma once
#include <fstream>
#include <string>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace aprsph {

// A line of /proc/self/status in bytes ("VmRSS" the resident set, "VmHWM" its peak); 0 where there
// is no such file or line.
inline double process_status_bytes(const std::string& key) {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind(key + ":", 0) == 0) return 1024.0 * std::stod(line.substr(key.size() + 1));
  return 0.0;
}

// Sets the peak resident set (VmHWM) back to the current one (Linux: 5 written to clear_refs), so
// a later VmHWM is the peak of what follows. Freed heap goes back to the system first (glibc keeps
// it otherwise, and a later run reusing it would not raise the peak: measured 7 bytes per particle).
inline void reset_peak_resident_set() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
  std::ofstream f("/proc/self/clear_refs");
  if (f) f << "5";
}

}  // namespace aprsph
