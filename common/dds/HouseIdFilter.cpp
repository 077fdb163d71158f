#include "common/dds/HouseIdFilter.h"

#include <array>
#include <bit>
#include <cstring>

namespace gei::dds {

using eprosima::fastdds::dds::IContentFilter;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {
// fastddsgen's names of the IDL structs that start with `@key long house_id`.
constexpr std::array<const char*, 4> kPerHouseTypes = {"gei::msg::MeterStatus", "gei::msg::FlexibilityRange",
                                                       "gei::msg::DispatchSignal", "gei::msg::MeterReading"};
}  // namespace

bool isPerHouseType(const std::string& type_name) {
  for (const char* t : kPerHouseTypes)
    if (type_name == t) return true;
  return false;
}

std::optional<std::int32_t> serializedHouseId(const eprosima::fastrtps::rtps::SerializedPayload_t& payload) {
  // Encapsulation header: 2 bytes kind (0x0000 CDR_BE, 0x0001 CDR_LE), 2 bytes options.
  if (payload.data == nullptr || payload.length < 8 || payload.data[0] != 0 || payload.data[1] > 1) return std::nullopt;
  std::uint32_t raw = 0;
  std::memcpy(&raw, payload.data + 4, sizeof raw);
  const bool little = payload.data[1] == 1;
  if (little != (std::endian::native == std::endian::little)) raw = __builtin_bswap32(raw);
  return static_cast<std::int32_t>(raw);
}

bool HouseIdFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const {
  const auto id = serializedHouseId(payload);
  return id && *id == house_id_;
}

HouseIdFilterFactory& HouseIdFilterFactory::instance() {
  static HouseIdFilterFactory factory;
  return factory;
}

ReturnCode_t HouseIdFilterFactory::create_content_filter(const char* filter_class_name, const char* type_name,
                                                         const eprosima::fastdds::dds::TopicDataType*,
                                                         const char* filter_expression,
                                                         const ParameterSeq& filter_parameters,
                                                         IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kClassName) != 0 || type_name == nullptr ||
      !isPerHouseType(type_name))
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  // Fast DDS passes a null expression when only the parameters change.
  if (filter_expression != nullptr && std::strcmp(filter_expression, kExpression) != 0)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  std::int32_t id = 0;
  try {
    std::size_t used = 0;
    const std::string text = filter_parameters[0];
    const long v = std::stol(text, &used);
    if (used != text.size() || v < INT32_MIN || v > INT32_MAX) return ReturnCode_t::RETCODE_BAD_PARAMETER;
    id = static_cast<std::int32_t>(v);
  } catch (...) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  delete static_cast<HouseIdFilter*>(filter_instance);
  filter_instance = new HouseIdFilter(id);
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t HouseIdFilterFactory::delete_content_filter(const char* filter_class_name,
                                                         IContentFilter* filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kClassName) != 0)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  delete static_cast<HouseIdFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace gei::dds
