#pragma once
// The SimClock's two audiences, as DDS partitions. The houses hear the phases they act on:
// 2 (ranges) and 0 (run over); a house's own MeterStatus for step k is its go-ahead for
// phase 4. The utility hears every phase. A house process then receives three datagrams a
// step (clock, MeterStatus, DispatchSignal) instead of five: at ~85 processes on 2 cores,
// the datagrams a house handles are most of what a step costs.
#include <string>

namespace gei::dds {

inline const std::string kHouseClockPartition = "houses";
inline const std::string kUtilityClockPartition = "utility";

// Whether the houses hear this phase of the SimClock.
inline bool housesHearPhase(int phase) { return phase == 2 || phase == 0; }

}  // namespace gei::dds
