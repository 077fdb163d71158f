// The per-house content filter reads house_id from the serialized sample: right for every
// per-house topic type as fastddsgen serializes it (fails if the IDL moves house_id), and
// strict about what it is asked to create.
#include <gtest/gtest.h>

#include <fastdds/dds/core/LoanableSequence.hpp>

#include "common/dds/HouseIdFilter.h"
#include "idl/GeiTopicsPubSubTypes.h"

using namespace gei::dds;
using eprosima::fastdds::dds::IContentFilter;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using ReturnCode_t = eprosima::fastrtps::types::ReturnCode_t;

namespace {
template <class PubSubType>
SerializedPayload_t serialized(typename PubSubType::type sample) {
  PubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return payload;
}

ReturnCode_t create(const char* cls, const char* type, const char* expr, std::vector<const char*> params,
                    IContentFilter*& out) {
  using ParamSeq = eprosima::fastdds::dds::LoanableSequence<const char*, std::true_type>;
  ParamSeq seq;
  seq.length(static_cast<ParamSeq::size_type>(params.size()));
  for (ParamSeq::size_type i = 0; i < seq.length(); ++i) seq[i] = params[static_cast<std::size_t>(i)];
  return HouseIdFilterFactory::instance().create_content_filter(cls, type, nullptr, expr, seq, out);
}
}  // namespace

TEST(dds_HouseIdFilter, ReadsTheHouseIdOfEveryPerHouseTopic) {
  gei::msg::DispatchSignal d;
  d.house_id(38);
  d.step(5);
  d.p_ref_kw(std::vector<double>(12, 1.5));
  EXPECT_EQ(serializedHouseId(serialized<gei::msg::DispatchSignalPubSubType>(d)), 38);
  gei::msg::MeterStatus s;
  s.house_id(99);
  s.step(7);
  EXPECT_EQ(serializedHouseId(serialized<gei::msg::MeterStatusPubSubType>(s)), 99);
  gei::msg::FlexibilityRange r;
  r.house_id(-4);
  r.lower_kw(std::vector<double>(12, -1.0));
  EXPECT_EQ(serializedHouseId(serialized<gei::msg::FlexibilityRangePubSubType>(r)), -4);
  gei::msg::MeterReading m;
  m.house_id(123456);
  m.p_kw(3.0);
  EXPECT_EQ(serializedHouseId(serialized<gei::msg::MeterReadingPubSubType>(m)), 123456);
  SerializedPayload_t tiny(2);
  tiny.length = 2;
  EXPECT_FALSE(serializedHouseId(tiny).has_value());
}

TEST(dds_HouseIdFilter, PassesOnlyItsHouse) {
  IContentFilter* f = nullptr;
  ASSERT_EQ(create(HouseIdFilterFactory::kClassName, "gei::msg::DispatchSignal", HouseIdFilterFactory::kExpression,
                   {"38"}, f),
            ReturnCode_t::RETCODE_OK);
  ASSERT_NE(f, nullptr);
  gei::msg::DispatchSignal d;
  d.house_id(38);
  const IContentFilter::FilterSampleInfo info{};
  EXPECT_TRUE(f->evaluate(serialized<gei::msg::DispatchSignalPubSubType>(d), info, {}));
  d.house_id(39);
  EXPECT_FALSE(f->evaluate(serialized<gei::msg::DispatchSignalPubSubType>(d), info, {}));
  // New parameters (expression null): the same instance slot now passes house 39.
  ASSERT_EQ(create(HouseIdFilterFactory::kClassName, "gei::msg::DispatchSignal", nullptr, {"39"}, f),
            ReturnCode_t::RETCODE_OK);
  EXPECT_TRUE(f->evaluate(serialized<gei::msg::DispatchSignalPubSubType>(d), info, {}));
  EXPECT_EQ(HouseIdFilterFactory::instance().delete_content_filter(HouseIdFilterFactory::kClassName, f),
            ReturnCode_t::RETCODE_OK);
}

TEST(dds_HouseIdFilter, RefusesWhatItCannotFilter) {
  IContentFilter* f = nullptr;
  const char* cls = HouseIdFilterFactory::kClassName;
  const char* expr = HouseIdFilterFactory::kExpression;
  EXPECT_NE(create(cls, "gei::msg::GridState", expr, {"1"}, f), ReturnCode_t::RETCODE_OK);  // no house_id first
  EXPECT_NE(create(cls, "gei::msg::DispatchSignal", "step = %0", {"1"}, f), ReturnCode_t::RETCODE_OK);
  EXPECT_NE(create(cls, "gei::msg::DispatchSignal", expr, {"38x"}, f), ReturnCode_t::RETCODE_OK);
  EXPECT_NE(create(cls, "gei::msg::DispatchSignal", expr, {}, f), ReturnCode_t::RETCODE_OK);
  EXPECT_NE(create("DDSSQL", "gei::msg::DispatchSignal", expr, {"1"}, f), ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(f, nullptr);
}
