#include "gei_agent/house/CoarseRusage.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

namespace {
constexpr long long kRefreshNs = 1'000'000;  // 1 ms
thread_local rusage cached{};
thread_local long long cached_at_ns = -1;
thread_local long kernel_calls = 0;

long long monotonicCoarseNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC_COARSE, &now);  // vDSO: no syscall
  return static_cast<long long>(now.tv_sec) * 1'000'000'000LL + now.tv_nsec;
}
}  // namespace

// Interposes libc's getrusage for the whole process (the executable's definition wins).
extern "C" int getrusage(int who, rusage* usage) {
  if (who != RUSAGE_SELF) return static_cast<int>(syscall(SYS_getrusage, who, usage));
  const long long now = monotonicCoarseNs();
  if (cached_at_ns < 0 || now - cached_at_ns >= kRefreshNs) {
    if (syscall(SYS_getrusage, who, &cached) != 0) return -1;
    cached_at_ns = now;
    ++kernel_calls;
  }
  *usage = cached;
  return 0;
}

namespace gei::house {
long kernelRusageCalls() { return kernel_calls; }
}  // namespace gei::house
