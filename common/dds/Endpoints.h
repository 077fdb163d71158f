#pragma once
// Typed writer and reader handles over one topic. The QoS comes from the XML profile
// "<Topic>.writer" / "<Topic>.reader". Readers only hand out valid samples.
//
// The per-house topics of DESIGN.md (MeterStatus, DispatchSignal) travel on one DDS topic
// per house, "<Topic>.house_<id>", same type and QoS: a house's reader is matched with its
// own writer only, so no other house's sample ever reaches its process. One keyed topic
// with writer-side content filters kept the data away too (once the writers had no
// liveliness lease: Fast DDS 2.9 filters only then), but its reliability protocol sent
// every house a GAP and a heartbeat for every other house's sample (about 2,000 sends a
// step from grid_sim and as many from the utility).
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "common/dds/HouseParticipants.h"
#include "common/dds/Participant.h"
#include "idl/GeiTopics.h"

namespace gei::dds {

// The DDS topic that carries one house's samples of a per-house topic.
inline std::string houseTopic(const std::string& topic_name, int house_id) {
  return topic_name + ".house_" + std::to_string(house_id);
}

// The house a sample of a per-house topic belongs to: its house_id; for a StepDone, the id
// in its participant name "house_<id>" (-1 for any other name).
template <class Sample>
int houseOf(const Sample& s) {
  if constexpr (std::is_same_v<Sample, gei::msg::StepDone>) {
    const std::string& name = s.participant();
    constexpr std::string_view prefix = "house_";
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return -1;
    int id = 0;
    for (size_t i = prefix.size(); i < name.size(); ++i) {
      if (name[i] < '0' || name[i] > '9' || id > 100000000) return -1;
      id = id * 10 + (name[i] - '0');
    }
    return id;
  } else {
    return s.house_id();
  }
}

// Where an endpoint's QoS comes from and which partition it is in.
struct EndpointOptions {
  std::string profile;    // the topic whose QoS profile applies (default: the topic itself)
  std::string partition;  // DDS partition (default: the default partition)

  static EndpointOptions profileOf(std::string topic) {
    EndpointOptions o;
    o.profile = std::move(topic);
    return o;
  }
  static EndpointOptions inPartition(std::string name) {
    EndpointOptions o;
    o.partition = std::move(name);
    return o;
  }
};

// Which writers a reader takes samples from, by the writing participant's GUID prefix:
// admit() is asked for every sample (a refused one is dropped and counted), unmatched()
// told when a writer stops matching (its participant left, or its lease ran out). Needs a
// reader in onSamples() mode, whose listener hears the unmatching.
class WriterGate {
 public:
  using Prefix = eprosima::fastrtps::rtps::GuidPrefix_t;
  virtual ~WriterGate() = default;
  virtual bool admit(const Prefix& writer) = 0;
  virtual void unmatched(const Prefix& writer) = 0;
};

template <class PubSubType>
class Writer {
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

 public:
  using Sample = typename PubSubType::type;
  Writer(Participant& p, const std::string& topic_name, const EndpointOptions& options = {})
      : publisher_(p.publisher(options.partition)) {
    auto& topic = p.template topic<PubSubType>(topic_name);
    const std::string name = (options.profile.empty() ? topic_name : options.profile) + ".writer";
    eprosima::fastdds::dds::DataWriterQos qos;
    if (publisher_.get_datawriter_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS QoS file has no profile '" + name + "'");
    writer_ = publisher_.create_datawriter(&topic, qos);
    if (writer_ == nullptr) throw std::runtime_error("cannot create DDS writer for " + topic_name);
  }
  ~Writer() { publisher_.delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // False when the middleware refused the sample (e.g. a sequence over its bound).
  bool write(const Sample& s) { return writer_->write(const_cast<Sample*>(&s)); }
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }

 private:
  eprosima::fastdds::dds::Publisher& publisher_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

template <class PubSubType>
class Reader {
 public:
  using Sample = typename PubSubType::type;
  Reader(Participant& p, const std::string& topic_name, const EndpointOptions& options = {})
      : participant_(p), subscriber_(p.subscriber(options.partition)) {
    auto& topic = p.template topic<PubSubType>(topic_name);
    const std::string name = (options.profile.empty() ? topic_name : options.profile) + ".reader";
    reader_ = subscriber_.create_datareader_with_profile(&topic, name);
    if (reader_ == nullptr) throw std::runtime_error("cannot create DDS reader for " + topic_name + " (" + name + ")");
    auto& cond = reader_->get_statuscondition();
    cond.set_enabled_statuses(eprosima::fastdds::dds::StatusMask::data_available());
    p.attach(cond);
  }
  ~Reader() {
    if (listener_) reader_->set_listener(nullptr);
    else participant_.detach(reader_->get_statuscondition());
    subscriber_.delete_datareader(reader_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // From now on, hands every new sample to `on_samples` on Fast DDS's receive thread
  // instead of waking the participant's WaitSet (first those already waiting, on this
  // thread). A sample then costs its process one thread wake-up instead of two, and a
  // wake-up is the largest cost a house process has in this VM (perf: a third of its CPU
  // is spent switching threads). `on_samples` runs with this reader's lock held: it must
  // not take from other readers, and whatever it locks must never be held by a thread
  // that then takes from this reader.
  void onSamples(std::function<void(std::vector<Sample>)> on_samples) {
    if (!listener_) participant_.detach(reader_->get_statuscondition());
    listener_ = std::make_unique<Listener>(*this, std::move(on_samples));
    reader_->set_listener(listener_.get(), eprosima::fastdds::dds::StatusMask::data_available()
                                               << eprosima::fastdds::dds::StatusMask::subscription_matched());
    if (auto waiting = takeAll(); !waiting.empty()) listener_->on_samples(std::move(waiting));
  }

  // Only samples from writers `gate` admits, from now on (see WriterGate).
  void setGate(std::shared_ptr<WriterGate> gate) { gate_ = std::move(gate); }

  // Takes every valid sample waiting (oldest first).
  std::vector<Sample> takeAll() {
    std::vector<Sample> out;
    Sample s;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if (gate_ && !gate_->admit(eprosima::fastrtps::rtps::iHandle2GUID(info.publication_handle).guidPrefix)) continue;
      out.push_back(s);
    }
    return out;
  }
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }

 private:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    Listener(Reader& r, std::function<void(std::vector<Sample>)> f) : reader(r), on_samples(std::move(f)) {}
    void on_data_available(eprosima::fastdds::dds::DataReader*) override {
      if (auto samples = reader.takeAll(); !samples.empty()) on_samples(std::move(samples));
    }
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& st) override {
      if (st.current_count_change < 0 && reader.gate_)
        reader.gate_->unmatched(eprosima::fastrtps::rtps::iHandle2GUID(st.last_publication_handle).guidPrefix);
    }
    Reader& reader;
    std::function<void(std::vector<Sample>)> on_samples;
  };
  Participant& participant_;
  eprosima::fastdds::dds::Subscriber& subscriber_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::shared_ptr<WriterGate> gate_;
  std::unique_ptr<Listener> listener_;
};

// The reader of one house on a per-house topic: the house id is fixed at construction;
// its DDS topic carries that house's samples only, and the id is checked again on take.
template <class PubSubType>
class HouseReader {
 public:
  using Sample = typename PubSubType::type;
  HouseReader(Participant& p, const std::string& topic_name, int house_id)
      : reader_(p, houseTopic(topic_name, house_id), EndpointOptions::profileOf(topic_name)), house_id_(house_id) {}
  std::vector<Sample> takeAll() { return ownOnly(reader_.takeAll()); }
  // As Reader::onSamples, with this house's samples only.
  void onSamples(std::function<void(std::vector<Sample>)> on_samples) {
    reader_.onSamples([this, f = std::move(on_samples)](std::vector<Sample> all) {
      if (auto own = ownOnly(std::move(all)); !own.empty()) f(std::move(own));
    });
  }
  int matched() const { return reader_.matched(); }
  int houseId() const { return house_id_; }
  // Samples that came on this house's topic under another house's key, dropped: a
  // writer's mistake (or, without DDS Security, an impersonation).
  int foreignSamples() const { return foreign_.load(); }

 private:
  std::vector<Sample> ownOnly(std::vector<Sample> all) {
    const auto before = all.size();
    std::erase_if(all, [this](const Sample& s) { return houseOf(s) != house_id_; });
    foreign_ += static_cast<int>(before - all.size());
    return all;
  }
  Reader<PubSubType> reader_;
  int house_id_;
  std::atomic<int> foreign_{0};
};

// The writer of a per-house topic for a known set of houses: each sample goes out on its
// house's DDS topic.
template <class PubSubType>
class HouseWriter {
 public:
  using Sample = typename PubSubType::type;
  HouseWriter(Participant& p, const std::string& topic_name, const std::vector<int>& house_ids)
      : HouseWriter([&p](int) -> Participant& { return p; }, topic_name, house_ids) {}
  // Each house's topic on the participant `of` gives for it (HouseParticipants).
  HouseWriter(const ParticipantOfHouse& of, const std::string& topic_name, const std::vector<int>& house_ids) {
    for (int id : house_ids)
      writers_.emplace(id, std::make_unique<Writer<PubSubType>>(of(id), houseTopic(topic_name, id),
                                                                EndpointOptions::profileOf(topic_name)));
  }
  // False for a house it has no topic for, or when the middleware refused the sample.
  bool write(const Sample& s) {
    const auto it = writers_.find(houseOf(s));
    return it != writers_.end() && it->second->write(s);
  }
  // Readers matched, summed over the houses' topics.
  int matched() const {
    int n = 0;
    for (const auto& [id, w] : writers_) n += w->matched();
    return n;
  }

 private:
  std::map<int, std::unique_ptr<Writer<PubSubType>>> writers_;
};

// Every house's samples of a per-house topic (the recorder's view), oldest first per house.
template <class PubSubType>
class AllHousesReader {
 public:
  using Sample = typename PubSubType::type;
  AllHousesReader(Participant& p, const std::string& topic_name, const std::vector<int>& house_ids)
      : AllHousesReader([&p](int) -> Participant& { return p; }, topic_name, house_ids) {}
  // Each house's topic on the participant `of` gives for it (HouseParticipants).
  AllHousesReader(const ParticipantOfHouse& of, const std::string& topic_name, const std::vector<int>& house_ids) {
    for (int id : house_ids) readers_.push_back(std::make_unique<HouseReader<PubSubType>>(of(id), topic_name, id));
  }
  // As Reader::onSamples, for every house's topic.
  void onSamples(const std::function<void(std::vector<Sample>)>& on_samples) {
    for (auto& r : readers_) r->onSamples(on_samples);
  }
  // Summed over the houses (HouseReader::foreignSamples).
  int foreignSamples() const {
    int n = 0;
    for (const auto& r : readers_) n += r->foreignSamples();
    return n;
  }
  std::vector<Sample> takeAll() {
    std::vector<Sample> out;
    for (auto& r : readers_) {
      auto part = r->takeAll();
      out.insert(out.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
    }
    return out;
  }

 private:
  std::vector<std::unique_ptr<HouseReader<PubSubType>>> readers_;
};

}  // namespace gei::dds
