#pragma once
// "I finished phase p of step k": the barrier message every node sends to grid_sim. A
// house sends it on its own topic, StepDone.house_<id> (houseTopic), the hubs on StepDone.
#include <string>

#include "common/dds/Endpoints.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::dds {

class StepDoneWriter {
 public:
  StepDoneWriter(Participant& p, std::string participant_name, const std::string& topic_name = "StepDone")
      : writer_(p, topic_name, EndpointOptions::profileOf("StepDone")), name_(std::move(participant_name)) {}
  // step = -1, phase = 0: "ready" (entities created).
  bool write(int step, int phase, bool ok, const std::string& note = "") {
    gei::msg::StepDone d;
    d.participant(name_);
    d.step(step);
    d.phase(phase);
    d.ok(ok);
    d.note(note.substr(0, 250));
    return writer_.write(d);
  }
  int matched() const { return writer_.matched(); }

 private:
  Writer<gei::msg::StepDonePubSubType> writer_;
  std::string name_;
};

}  // namespace gei::dds
