#include "common/core/SimTime.h"

#include <cstdio>

#include "common/core/Error.h"

namespace gei {

SimSeconds parseClock(const std::string& hhmm, const std::string& what) {
  int h = -1, m = -1;
  char tail = 0;
  if (std::sscanf(hhmm.c_str(), "%d:%d%c", &h, &m, &tail) != 2 || h < 0 || h > 23 || m < 0 ||
      m > 59) {
    throw InputError(what + ": expected a clock time HH:MM, got '" + hhmm + "'");
  }
  return SimSeconds{h} * 3600 + SimSeconds{m} * 60;
}

std::string formatClock(SimSeconds t_s) {
  const auto minutes = t_s / 60;
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02d:%02d", static_cast<int>(minutes / 60),
                static_cast<int>(minutes % 60));
  return buf;
}

}  // namespace gei
