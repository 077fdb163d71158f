#pragma once
// The content filter of the per-house readers ("house_id = %0"), evaluated on the
// serialized sample: house_id is the first member of every per-house topic, so the filter
// reads 4 bytes after the CDR encapsulation header. Fast DDS's built-in SQL filter builds a
// DynamicData per sample and reader instead; the utility's writer evaluates the filter
// for each of its 85 dispatch signals against each of 85 house readers every step.
// Every Participant registers this factory, so writers filter on their side.
#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace gei::dds {

// Fast DDS's filter interfaces have no virtual destructor; ours are final and deleted only
// through their own type.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnon-virtual-dtor"
class HouseIdFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  explicit HouseIdFilter(std::int32_t house_id) : house_id_(house_id) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& info,
                const GUID_t& reader_guid) const override;
  std::int32_t houseId() const { return house_id_; }

 private:
  std::int32_t house_id_;
};

class HouseIdFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  static constexpr const char* kClassName = "GEI_HOUSE_ID";
  static constexpr const char* kExpression = "house_id = %0";
  // The one instance every participant registers.
  static HouseIdFilterFactory& instance();

  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};
#pragma GCC diagnostic pop

// The house id of a serialized per-house sample (nullopt when too short or not CDR).
std::optional<std::int32_t> serializedHouseId(const eprosima::fastrtps::rtps::SerializedPayload_t& payload);
// Whether `type_name` is a per-house topic type whose first member is house_id.
bool isPerHouseType(const std::string& type_name);

}  // namespace gei::dds
