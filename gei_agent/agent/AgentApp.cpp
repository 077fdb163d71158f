#include "gei_agent/agent/AgentApp.h"

#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <unistd.h>

#include "common/core/ExitCode.h"
#include "common/dds/ClockPartitions.h"
#include "common/dds/Endpoints.h"
#include "common/dds/StepDoneWriter.h"
#include "common/runtime/Node.h"
#include "idl/GeiTopicsPubSubTypes.h"

namespace gei::agent {

using namespace std::chrono;

namespace {
// How many times a house joins again when grid_sim and the utility have not matched its
// endpoints within runtime.join_wait_s (then it goes on as it is).
constexpr int kJoinRetries = 3;
}  // namespace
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
// The house's participant and its endpoints.
struct HouseBus {
  HouseBus(const runtime::NodeOptions& o, int house_id, const std::string& me)
      : participant({o.domain_id, me, o.qos_file}),
        clock_in(participant, "SimClock", dds::EndpointOptions::inPartition(dds::kHouseClockPartition)),
        status_in(participant, "MeterStatus", house_id),
        dispatch_in(participant, "DispatchSignal", house_id),
        // Everything a house writes goes on its own topics, so that a permission names them.
        range_out(participant, dds::houseTopic("FlexibilityRange", house_id), dds::EndpointOptions::profileOf("FlexibilityRange")),
        meter_out(participant, dds::houseTopic("MeterReading", house_id), dds::EndpointOptions::profileOf("MeterReading")),
        done_out(participant, me, dds::houseTopic("StepDone", house_id)) {}
  // The peers' endpoints not matched yet: grid_sim's clock, status, reading, range and
  // StepDone readers or writers, the utility's dispatch writer and range reader.
  std::vector<std::string> unmatched() const {
    std::vector<std::string> missing;
    if (clock_in.matched() < 1) missing.push_back("grid_sim's clock");
    if (status_in.matched() < 1) missing.push_back("grid_sim's MeterStatus");
    if (meter_out.matched() < 1) missing.push_back("grid_sim's MeterReading reader");
    if (done_out.matched() < 1) missing.push_back("grid_sim's StepDone reader");
    if (dispatch_in.matched() < 1) missing.push_back("the utility's DispatchSignal");
    if (range_out.matched() < 2) missing.push_back("a FlexibilityRange reader (grid_sim's and the utility's)");
    return missing;
  }
  dds::Participant participant;
  dds::Reader<SimClockPubSubType> clock_in;
  dds::HouseReader<MeterStatusPubSubType> status_in;
  dds::HouseReader<DispatchSignalPubSubType> dispatch_in;
  dds::Writer<FlexibilityRangePubSubType> range_out;
  dds::Writer<MeterReadingPubSubType> meter_out;
  dds::StepDoneWriter done_out;
};

// The loop's outbox: the house's own topics, on whichever participant is the bus now.
class DdsOutbox : public HouseOutbox {
 public:
  explicit DdsOutbox(const std::unique_ptr<HouseBus>& bus) : bus_(bus) {}
  bool range(const gei::msg::FlexibilityRange& r) override { return bus_->range_out.write(r); }
  bool reading(const gei::msg::MeterReading& m) override { return bus_->meter_out.write(m); }
  bool done(int step, int phase, bool ok, const std::string& note) override { return bus_->done_out.write(step, phase, ok, note); }

 private:
  const std::unique_ptr<HouseBus>& bus_;
};

std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}
}  // namespace

int AgentApp::run(const std::atomic<bool>& stop) {
  // The samples drive the house from Fast DDS's receive thread (Reader::onSamples); this
  // thread only watches the time. `mutex` serializes the two and outlives the readers.
  std::mutex mutex;
  std::condition_variable finished;
  bool closed = false;
  bool switching = false;  // the bus is being replaced: samples in flight are dropped

  const std::string me = "house_" + std::to_string(house_id_);
  // Joins the bus and waits until grid_sim and the utility match every endpoint. A secured
  // pair whose handshake stalls in Fast DDS 2.9 never matches (one house of 85, now and
  // then, unheard by the utility for a whole run): a new participant gets new handshakes.
  auto bus = std::make_unique<HouseBus>(options_, house_id_, me);
  log_->info("DDS: {}", bus->participant.description());
  for (int attempt = 1;; ++attempt) {
    const auto until = steady_clock::now() + duration_cast<steady_clock::duration>(duration<double>(scenario_.runtime.join_wait_s));
    while (!bus->unmatched().empty() && steady_clock::now() < until && !stop.load())
      std::this_thread::sleep_for(milliseconds(50));
    if (stop.load()) return kExitInterrupted;
    const auto missing = bus->unmatched();
    if (missing.empty()) break;
    if (attempt > kJoinRetries) {
      log_->warn("still not matched with {} after {} attempts; going on (grid_sim counts it absent if it is not heard)",
                 joined(missing), attempt);
      break;
    }
    log_->warn("not matched with {} after {:.0f} s; joining the bus again with a new participant", joined(missing), scenario_.runtime.join_wait_s);
    bus.reset();
    bus = std::make_unique<HouseBus>(options_, house_id_, me);
  }
  DdsOutbox outbox(bus);
  HouseLoop loop(scenario_, house_id_, *house_, *log_, outbox, options_.out_dir, faults_);
  loop.rejoinAfterSilence(bus->participant.lease());

  const std::string kind = house_->hasGei() ? "gei" : "passive";
  // The pid makes each process's "ready" its own: a resumed grid_sim tells a restart from history.
  const std::string ready = kind + "; pid " + std::to_string(::getpid());
  bus->done_out.write(-1, 0, true, loop.startNote().empty() ? ready : ready + "; " + loop.startNote());

  // Runs `f` on the loop unless the run is over; wakes this thread when it decides the end.
  auto feed = [&](auto&& f) {
    std::lock_guard<std::mutex> lock(mutex);
    if (closed || switching || loop.result()) return;
    f();
    if (loop.result()) finished.notify_all();
  };
  auto attach = [&](HouseBus& b) {
    b.clock_in.onSamples([&](std::vector<gei::msg::SimClock> c) { feed([&] { loop.onClocks(c); }); });
    b.status_in.onSamples([&](std::vector<gei::msg::MeterStatus> m) { feed([&] { loop.onStatus(std::move(m)); }); });
    b.dispatch_in.onSamples([&](std::vector<gei::msg::DispatchSignal> d) { feed([&] { loop.onDispatch(std::move(d)); }); });
  };
  attach(*bus);
  int rejoins = 0;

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
    // grid_sim is gone when its clock writer is unmatched (it left, or its participant's
    // lease ran out). Read outside the mutex: the reader's lock is never taken under it.
    const bool gone = bus->clock_in.matched() == 0;
    feed([&] { loop.onTimer(steady_clock::now() - started, gone); });

    // Counted absent although it keeps saying "back": a new participant, as at start-up
    // (the old one goes first: with unicast discovery both would want its fixed port).
    bool rejoin = false;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (loop.wantsRejoin() && !loop.result()) {
        loop.rejoined();
        rejoin = rejoins < kJoinRetries;
        switching = rejoin;
      }
    }
    if (rejoin) {
      ++rejoins;
      log_->warn("joining the bus again with a new participant ({} of {})", rejoins, kJoinRetries);
      bus.reset();
      bus = std::make_unique<HouseBus>(options_, house_id_, me);
      {
        std::lock_guard<std::mutex> lock(mutex);
        switching = false;
      }
      attach(*bus);
    }
  }
  if (const int n = bus->status_in.foreignSamples() + bus->dispatch_in.foreignSamples(); n > 0)
    log_->warn("{} samples on this house's topics carried another house's id and were dropped", n);
  // A finished run leaves silently: 340 houses saying goodbye at once can abort a hub.
  if (rc == kExitOk) runtime::exitFinishedRun(*log_, rc);
  std::lock_guard<std::mutex> lock(mutex);
  closed = true;  // callbacks still in flight return at once; the readers go next
  return rc;
}

}  // namespace gei::agent
