#pragma once
// Simulated time: integer seconds since midnight of the scenario day.
#include <cstdint>
#include <string>

namespace gei {

using SimSeconds = std::int64_t;

// "HH:MM" -> seconds since midnight; throws InputError naming `what` on a bad value.
SimSeconds parseClock(const std::string& hhmm, const std::string& what);
// seconds since midnight -> "HH:MM" (seconds are truncated).
std::string formatClock(SimSeconds t_s);

}  // namespace gei
