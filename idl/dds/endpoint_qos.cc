#include "idl/dds/endpoint_qos.h"

#include <algorithm>

namespace col::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

template <typename Qos>
void ApplyCommon(const TopicQos& t, Qos* q) {
  q->reliability().kind = t.reliability == Reliability::kReliable
                              ? fdds::RELIABLE_RELIABILITY_QOS
                              : fdds::BEST_EFFORT_RELIABILITY_QOS;
  q->reliability().max_blocking_time = eprosima::fastrtps::Duration_t(
      static_cast<int32_t>(t.max_blocking_ms / 1000), (t.max_blocking_ms % 1000) * 1000000u);
  q->durability().kind = t.durability == Durability::kTransientLocal
                             ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                             : fdds::VOLATILE_DURABILITY_QOS;
  const int32_t max_samples = std::max(t.max_samples, t.depth);
  if (t.history == HistoryKind::kKeepAll) {
    q->history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  } else {
    q->history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q->history().depth = t.depth;
  }
  // Unkeyed topics hold one instance (pitfall 3: max_samples >= instances x per-instance).
  q->resource_limits().max_instances = 1;
  q->resource_limits().max_samples = max_samples;
  q->resource_limits().max_samples_per_instance = max_samples;
  q->resource_limits().allocated_samples = std::min<int32_t>(max_samples, 64);
  // The type is unbounded: slots start at the type's size and grow; no data sharing.
  q->endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  q->data_sharing().off();
}

}  // namespace

void ApplyTopicQos(const TopicQos& topic, fdds::DataWriterQos* qos) { ApplyCommon(topic, qos); }
void ApplyTopicQos(const TopicQos& topic, fdds::DataReaderQos* qos) { ApplyCommon(topic, qos); }

}  // namespace col::dds
