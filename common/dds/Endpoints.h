#pragma once
// Typed writer and reader handles over one topic. The QoS comes from the XML profile
// "<Topic>.writer" / "<Topic>.reader". Readers only hand out valid samples.
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dds/HouseIdFilter.h"
#include "common/dds/Participant.h"

namespace gei::dds {

// Filtered readers one writer serves writer-side (one per house, as the keyed topics' 512
// instances in gei_qos.xml).
constexpr std::size_t kMaxReaderFilters = 512;

template <class PubSubType>
class Writer {
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

 public:
  using Sample = typename PubSubType::type;
  Writer(Participant& p, const std::string& topic_name) : participant_(p) {
    auto& topic = p.template topic<PubSubType>(topic_name);
    eprosima::fastdds::dds::DataWriterQos qos;
    if (p.publisher().get_datawriter_qos_from_profile(topic_name + ".writer", qos) != ReturnCode_t::RETCODE_OK)
      throw std::runtime_error("DDS QoS file has no profile '" + topic_name + ".writer'");
    // Writer-side content filtering for every house reader: Fast DDS keeps at most 32 remote
    // filters by default (not settable in its XML) and sends everything to the others,
    // which then filter on receipt: 53 houses were getting all 85 dispatch signals.
    qos.writer_resource_limits().reader_filters_allocation =
        eprosima::fastrtps::ResourceLimitedContainerConfig(0, kMaxReaderFilters, 16);
    writer_ = p.publisher().create_datawriter(&topic, qos);
    if (writer_ == nullptr) throw std::runtime_error("cannot create DDS writer for " + topic_name);
  }
  ~Writer() { participant_.publisher().delete_datawriter(writer_); }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // False when the middleware refused the sample (e.g. a sequence over its bound).
  bool write(const Sample& s) { return writer_->write(const_cast<Sample*>(&s)); }
  int matched() const {
    eprosima::fastdds::dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }
  // Fast DDS 2.9 applies the readers' content filters on the writer side only for a
  // writer of infinite liveliness with room for reader filters (DataWriterImpl::enable);
  // any other sends every sample to every reader, whatever their filters.
  bool filtersOnWriterSide() const {
    const auto qos = writer_->get_qos();
    return qos.liveliness().lease_duration.is_infinite() &&
           qos.writer_resource_limits().reader_filters_allocation.maximum > 0;
  }

 private:
  Participant& participant_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

template <class PubSubType>
class Reader {
 public:
  using Sample = typename PubSubType::type;
  Reader(Participant& p, const std::string& topic_name) : Reader(p, topic_name, nullptr) {}
  ~Reader() {
    participant_.detach(reader_->get_statuscondition());
    participant_.subscriber().delete_datareader(reader_);
    if (filtered_ != nullptr) participant_.domain().delete_contentfilteredtopic(filtered_);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Takes every valid sample waiting (oldest first).
  std::vector<Sample> takeAll() {
    std::vector<Sample> out;
    Sample s;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) out.push_back(s);
    }
    return out;
  }
  // Number of live matched writers (liveliness): 0 after the writer's process died.
  int aliveWriters() const {
    eprosima::fastdds::dds::LivelinessChangedStatus st;
    reader_->get_liveliness_changed_status(st);
    return st.alive_count;
  }
  int matched() const {
    eprosima::fastdds::dds::SubscriptionMatchedStatus st;
    reader_->get_subscription_matched_status(st);
    return st.current_count;
  }

 protected:
  using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;
  // With a house id, the reader sees only that house's samples (HouseIdFilter.h).
  Reader(Participant& p, const std::string& topic_name, const int* house_id)
      : participant_(p) {
    auto& topic = p.template topic<PubSubType>(topic_name);
    eprosima::fastdds::dds::TopicDescription* description = &topic;
    if (house_id != nullptr) {
      filtered_ = p.domain().create_contentfilteredtopic(
          topic_name + "_house_" + std::to_string(*house_id), &topic, HouseIdFilterFactory::kExpression,
          {std::to_string(*house_id)}, HouseIdFilterFactory::kClassName);
      if (filtered_ == nullptr) {
        throw std::runtime_error("cannot create content filter on " + topic_name);
      }
      description = filtered_;
    }
    reader_ = p.subscriber().create_datareader_with_profile(description, topic_name + ".reader");
    if (reader_ == nullptr) throw std::runtime_error("cannot create DDS reader for " + topic_name);
    auto& cond = reader_->get_statuscondition();
    cond.set_enabled_statuses(eprosima::fastdds::dds::StatusMask::data_available());
    p.attach(cond);
  }

 private:
  Participant& participant_;
  eprosima::fastdds::dds::ContentFilteredTopic* filtered_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

// A reader of a per-house keyed topic that can only ever see one house's samples:
// the house id is fixed at construction and enforced by a content filter (applied
// writer-side by Fast DDS, so other houses' samples are not even sent), and checked
// again on take.
template <class PubSubType>
class HouseReader : private Reader<PubSubType> {
 public:
  using Sample = typename PubSubType::type;
  HouseReader(Participant& p, const std::string& topic_name, int house_id)
      : Reader<PubSubType>(p, topic_name, &house_id), house_id_(house_id) {}
  std::vector<Sample> takeAll() {
    auto all = Reader<PubSubType>::takeAll();
    std::erase_if(all, [this](const Sample& s) { return s.house_id() != house_id_; });
    return all;
  }
  using Reader<PubSubType>::aliveWriters;
  using Reader<PubSubType>::matched;
  int houseId() const { return house_id_; }

 private:
  int house_id_;
};

}  // namespace gei::dds
