// The process's getrusage() is the coarse one (CoarseRusage.cpp), and it still tells the
// truth to within its refresh interval: monotonic, and close to the kernel's own figure.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>

#include "gei_agent/house/CoarseRusage.h"

namespace {
double userSeconds(const rusage& u) { return u.ru_utime.tv_sec + 1e-6 * u.ru_utime.tv_usec; }
void burnCpu(std::chrono::milliseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  volatile double x = 0;
  while (std::chrono::steady_clock::now() < end) x = x + 1.0;
}
}  // namespace

TEST(house_CoarseRusage, RepeatedCallsWithinAMillisecondDoNotReachTheKernel) {
  rusage u{};
  ASSERT_EQ(getrusage(RUSAGE_SELF, &u), 0);
  const long before = gei::house::kernelRusageCalls();
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(getrusage(RUSAGE_SELF, &u), 0);
  // 1000 calls take far less than the 20+ ms it would need to refresh 20 times.
  EXPECT_LT(gei::house::kernelRusageCalls() - before, 20);
}

TEST(house_CoarseRusage, StaysMonotonicAndCloseToTheKernelsFigure) {
  rusage prev{};
  ASSERT_EQ(getrusage(RUSAGE_SELF, &prev), 0);
  for (int round = 0; round < 5; ++round) {
    burnCpu(std::chrono::milliseconds(30));
    rusage coarse{}, exact{};
    ASSERT_EQ(getrusage(RUSAGE_SELF, &coarse), 0);
    ASSERT_EQ(syscall(SYS_getrusage, RUSAGE_SELF, &exact), 0);
    EXPECT_GE(userSeconds(coarse), userSeconds(prev));
    // Stale by at most the refresh interval plus scheduler granularity.
    EXPECT_LE(userSeconds(exact) - userSeconds(coarse), 0.015);
    prev = coarse;
  }
}

TEST(house_CoarseRusage, OtherTargetsGoStraightToTheKernel) {
  rusage u{};
  const long before = gei::house::kernelRusageCalls();
  EXPECT_EQ(getrusage(RUSAGE_CHILDREN, &u), 0);
  EXPECT_EQ(gei::house::kernelRusageCalls(), before);
  EXPECT_EQ(getrusage(12345, &u), -1);  // an invalid target is still an error
}
