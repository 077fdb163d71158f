#include "gei_agent/agent/AgentApp.h"

#include <chrono>
#include <condition_variable>
#include <mutex>

#include <unistd.h>

#include "common/core/ExitCode.h"
#include "common/dds/ClockPartitions.h"
#include "common/dds/Endpoints.h"
#include "common/dds/StepDoneWriter.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::agent {

using namespace std::chrono;
using gei::msg::DispatchSignalPubSubType;
using gei::msg::FlexibilityRangePubSubType;
using gei::msg::MeterReadingPubSubType;
using gei::msg::MeterStatusPubSubType;
using gei::msg::SimClockPubSubType;

AgentApp::AgentApp(const runtime::NodeOptions& options, scenario::Scenario scenario, int house_id,
                   std::unique_ptr<HouseBehaviour> house, std::shared_ptr<spdlog::logger> log, AgentFaults faults)
    : options_(options), scenario_(std::move(scenario)), house_id_(house_id),
      house_(std::move(house)), log_(std::move(log)), faults_(faults) {}

namespace {
// The loop's outbox: the house's own topics.
class DdsOutbox : public HouseOutbox {
 public:
  DdsOutbox(dds::Writer<FlexibilityRangePubSubType>& range_out, dds::Writer<MeterReadingPubSubType>& meter_out,
            dds::StepDoneWriter& done_out)
      : range_out_(range_out), meter_out_(meter_out), done_out_(done_out) {}
  bool range(const gei::msg::FlexibilityRange& r) override { return range_out_.write(r); }
  bool reading(const gei::msg::MeterReading& m) override { return meter_out_.write(m); }
  bool done(int step, int phase, bool ok, const std::string& note) override { return done_out_.write(step, phase, ok, note); }

 private:
  dds::Writer<FlexibilityRangePubSubType>& range_out_;
  dds::Writer<MeterReadingPubSubType>& meter_out_;
  dds::StepDoneWriter& done_out_;
};
}  // namespace

int AgentApp::run(const std::atomic<bool>& stop) {
  // The samples drive the house from Fast DDS's receive thread (Reader::onSamples); this
  // thread only watches the time. `mutex` serializes the two and outlives the readers.
  std::mutex mutex;
  std::condition_variable finished;
  bool closed = false;

  const std::string me = "house_" + std::to_string(house_id_);
  dds::Participant participant({options_.domain_id, me, options_.qos_file});
  log_->info("DDS: {}", participant.description());
  dds::Reader<SimClockPubSubType> clock_in(participant, "SimClock", dds::EndpointOptions::inPartition(dds::kHouseClockPartition));
  dds::HouseReader<MeterStatusPubSubType> status_in(participant, "MeterStatus", house_id_);
  dds::HouseReader<DispatchSignalPubSubType> dispatch_in(participant, "DispatchSignal", house_id_);
  // Everything a house writes goes on its own topics, so that a permission names them.
  dds::Writer<FlexibilityRangePubSubType> range_out(participant, dds::houseTopic("FlexibilityRange", house_id_),
                                                    dds::EndpointOptions::profileOf("FlexibilityRange"));
  dds::Writer<MeterReadingPubSubType> meter_out(participant, dds::houseTopic("MeterReading", house_id_),
                                                dds::EndpointOptions::profileOf("MeterReading"));
  dds::StepDoneWriter done_out(participant, me, dds::houseTopic("StepDone", house_id_));
  DdsOutbox outbox(range_out, meter_out, done_out);
  HouseLoop loop(scenario_, house_id_, *house_, *log_, outbox, options_.out_dir, faults_);

  const std::string kind = house_->hasGei() ? "gei" : "passive";
  // The pid makes each process's "ready" its own: a resumed grid_sim tells a restart from history.
  const std::string ready = kind + "; pid " + std::to_string(::getpid());
  done_out.write(-1, 0, true, loop.startNote().empty() ? ready : ready + "; " + loop.startNote());

  // Runs `f` on the loop unless the run is over; wakes this thread when it decides the end.
  auto feed = [&](auto&& f) {
    std::lock_guard<std::mutex> lock(mutex);
    if (closed || loop.result()) return;
    f();
    if (loop.result()) finished.notify_all();
  };
  clock_in.onSamples([&](std::vector<gei::msg::SimClock> c) { feed([&] { loop.onClocks(c); }); });
  status_in.onSamples([&](std::vector<gei::msg::MeterStatus> m) { feed([&] { loop.onStatus(std::move(m)); }); });
  dispatch_in.onSamples([&](std::vector<gei::msg::DispatchSignal> d) { feed([&] { loop.onDispatch(std::move(d)); }); });

  const auto started = steady_clock::now();
  int rc = kExitInterrupted;
  while (!stop.load()) {
    {
      std::unique_lock<std::mutex> lock(mutex);
      finished.wait_for(lock, milliseconds(100), [&] { return loop.result().has_value(); });
      if (loop.result()) {
        rc = *loop.result();
        break;
      }
    }
    // Liveliness is read outside the mutex: the reader's lock is never taken under it.
    const bool gone = clock_in.aliveWriters() == 0 && clock_in.matched() == 0;
    feed([&] { loop.onTimer(steady_clock::now() - started, gone); });
  }
  if (const int n = status_in.foreignSamples() + dispatch_in.foreignSamples(); n > 0)
    log_->warn("{} samples on this house's topics carried another house's id and were dropped", n);
  std::lock_guard<std::mutex> lock(mutex);
  closed = true;  // callbacks still in flight return at once; the readers go next
  return rc;
}

}  // namespace gei::agent
