#pragma once
// The recorder's copy of a step's dispatches (idl DispatchLog): the utility packs the
// DispatchSignals it sent into chunks of at most kDispatchLogChunk houses, grid_sim
// unpacks them. One sample per chunk instead of one per house: the recorder does not
// subscribe to the houses' dispatch topics.
#include <algorithm>
#include <string>
#include <vector>

#include "idl/GeiTopics.h"

namespace gei::dds {

inline constexpr std::size_t kDispatchLogChunk = 64;  // the IDL's sequence bound

inline std::vector<msg::DispatchLog> packDispatchLog(int step, const std::vector<msg::DispatchSignal>& sent) {
  std::vector<msg::DispatchLog> chunks;
  const std::size_t n = std::max<std::size_t>(1, (sent.size() + kDispatchLogChunk - 1) / kDispatchLogChunk);
  for (std::size_t c = 0; c < n; ++c) {
    msg::DispatchLog log;
    log.chunk(static_cast<int32_t>(c));
    log.step(step);
    log.chunks(static_cast<int32_t>(n));
    for (std::size_t i = c * kDispatchLogChunk; i < std::min(sent.size(), (c + 1) * kDispatchLogChunk); ++i) {
      msg::DispatchEntry e;
      e.house_id(sent[i].house_id());
      e.served(sent[i].served());
      e.p_ref_kw(sent[i].p_ref_kw());
      log.dispatches().push_back(e);
    }
    chunks.push_back(log);
  }
  return chunks;
}

// The DispatchSignals one chunk stands for.
inline std::vector<msg::DispatchSignal> unpackDispatchLog(const msg::DispatchLog& log) {
  std::vector<msg::DispatchSignal> out;
  for (const auto& e : log.dispatches()) {
    msg::DispatchSignal d;
    d.house_id(e.house_id());
    d.step(log.step());
    d.served(e.served());
    d.p_ref_kw(e.p_ref_kw());
    out.push_back(d);
  }
  return out;
}

}  // namespace gei::dds
