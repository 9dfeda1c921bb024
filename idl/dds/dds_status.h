// Translation of Fast DDS return codes into col::Status: the one place where a
// DDS error becomes a col error. Internal to idl/dds (pulls in Fast DDS types).
// Pure functions, safe from any thread.
#pragma once

#include <fastrtps/types/TypesBase.h>

#include <string_view>

#include "idl/base/status.h"

namespace col::dds {

// "RETCODE_TIMEOUT" and so on.
const char* ReturnCodeName(const eprosima::fastrtps::types::ReturnCode_t& code);

// Ok for RETCODE_OK; otherwise a Status whose code matches the failure and whose
// message is "<what>: DDS returned RETCODE_...".
Status FromReturnCode(const eprosima::fastrtps::types::ReturnCode_t& code, std::string_view what);

}  // namespace col::dds
