// Maps a TopicQos onto Fast DDS writer and reader QoS: the topic's semantics
// (reliability, durability, history, limits, memory policy) over the timing
// knobs the XML profile already set. Internal to idl/dds. Pure functions: safe
// from any thread (each call writes only the QoS object it is given).
#pragma once

#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "idl/dds/topics.h"

namespace col::dds {

void ApplyTopicQos(const TopicQos& topic, eprosima::fastdds::dds::DataWriterQos* qos);
void ApplyTopicQos(const TopicQos& topic, eprosima::fastdds::dds::DataReaderQos* qos);

}  // namespace col::dds
