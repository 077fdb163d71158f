#include "gei_agent/agent/GeiHouseAgent.h"

namespace gei::agent {

state::FlexRange GeiHouseAgent::estimateRange(SimSeconds t_k, int, int) {
  const auto r = house_.estimateRange(t_k);
  return {r.lower_kw, r.upper_kw, r.fallback()};
}

MeterOutcome GeiHouseAgent::operate(SimSeconds t_k, int, bool served, const std::vector<double>* dispatch_kw) {
  const auto m = house_.operate(t_k, served, dispatch_kw);
  MeterOutcome out;
  // Unserved, the house runs on its own PV and battery: the grid meter reads nothing.
  out.p_kw = served ? m.p_kw : 0.0;
  out.q_kvar = served ? m.q_kvar : 0.0;
  if (m.log.dispatch_status.rfind("rejected", 0) == 0) out.note = "dispatch " + m.log.dispatch_status;
  if (m.source != house::OpSource::kSolved)
    out.note += std::string(out.note.empty() ? "" : "; ") + "operation " + house::toString(m.source);
  return out;
}

std::string GeiHouseAgent::lastLogLine() const {
  return house_.log().empty() ? std::string() : house::houseLogCsvLine(house_.log().back());
}

}  // namespace gei::agent
