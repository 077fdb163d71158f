#pragma once
// One participant's writers at a time (the utility's ControlPlan and DispatchSignal at
// grid_sim): the first participant whose sample arrives is admitted; another's samples are
// refused and counted until the admitted one stops matching (it left, or its process died
// and its lease ran out), so a restarted utility is taken and a second concurrent one is
// not. Without DDS Security a GUID can be forged: this guards against accidents (a second
// utility started by mistake), not attackers.
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "common/dds/Endpoints.h"

namespace gei::dds {

class SingleParticipantGate : public WriterGate {
 public:
  bool admit(const Prefix& writer) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!admitted_) {
      admitted_ = writer;
      ever_admitted_.insert(writer);
    }
    if (*admitted_ == writer) return true;
    ++refused_by_[writer];
    last_refused_ = writer;
    return false;
  }
  void unmatched(const Prefix& writer) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (admitted_ && *admitted_ == writer) admitted_.reset();
  }
  // Samples refused from participants never admitted: a second utility's. A restarted
  // utility's samples refused until the dead one's lease ran out are not counted.
  int refused() const {
    std::lock_guard<std::mutex> lock(mutex_);
    int n = 0;
    for (const auto& [writer, count] : refused_by_)
      if (!ever_admitted_.count(writer)) n += count;
    return n;
  }
  // The last refused participant's GUID prefix, for a log line ("" before any).
  std::string lastRefused() const {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!last_refused_) return {};
    std::ostringstream out;
    out << *last_refused_;
    return out.str();
  }

 private:
  mutable std::mutex mutex_;
  std::optional<Prefix> admitted_;
  std::optional<Prefix> last_refused_;
  std::map<Prefix, int> refused_by_;
  std::set<Prefix> ever_admitted_;
};

}  // namespace gei::dds
