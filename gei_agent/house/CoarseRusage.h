#pragma once
// Ipopt 3.11 (Debian 12's) times every sub-step of every iteration with getrusage(), whether
// or not timing statistics are wanted: on this VM those syscalls were 25-30 % of a house
// solve (perf). CoarseRusage.cpp gives the process a getrusage() that, for RUSAGE_SELF,
// asks the kernel at most once per millisecond per thread and otherwise returns the last
// answer; every other `who` goes straight to the kernel. Ipopt uses the times only for its
// statistics and max_cpu_time, where 1 ms does not matter.

namespace gei::house {
// Number of getrusage(RUSAGE_SELF) calls that reached the kernel in this thread (for tests);
// calling it also keeps the interposing object linked into every program using gei_house.
long kernelRusageCalls();
}  // namespace gei::house
