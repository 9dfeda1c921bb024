// Opening a service's DDS endpoints in one line each: dds::Open creates the
// Reader<T> or Writer<T> of a topic from idl/dds/topics.h and assigns it into the
// std::optional member the service keeps it in, returning the Status of the
// creation. The message type of the optional and of the topic must agree (a
// compile error otherwise).
//
//   std::optional<dds::Reader<TransitionChunk>> transitions_;
//   std::optional<dds::Writer<SampleBatch>> batches_;
//   ...
//   COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kTransitions, &transitions_));
//   COL_RETURN_IF_ERROR(dds::Open(*participant_, dds::kSampleBatches, &batches_));
//
// Thread-safety: as Reader<T>::Create and Writer<T>::Create; call from the thread
// that owns the service's endpoints, before the threads that use them start.
// On an error `*out` is left as it was.
#pragma once

#include <optional>

#include "idl/base/status.h"
#include "idl/dds/participant.h"
#include "idl/dds/reader.h"
#include "idl/dds/topics.h"
#include "idl/dds/writer.h"

namespace col::dds {

template <typename T>
Status Open(Participant& participant, const Topic<T>& topic, std::optional<Reader<T>>* out,
            const ReaderOptions& options = {}) {
  COL_ASSIGN_OR_RETURN(auto reader, Reader<T>::Create(participant, topic, options));
  out->emplace(std::move(reader));
  return Status::Ok();
}

template <typename T>
Status Open(Participant& participant, const Topic<T>& topic, std::optional<Writer<T>>* out,
            const WriterOptions& options = {}) {
  COL_ASSIGN_OR_RETURN(auto writer, Writer<T>::Create(participant, topic, options));
  out->emplace(std::move(writer));
  return Status::Ok();
}

}  // namespace col::dds
