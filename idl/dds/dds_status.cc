#include "idl/dds/dds_status.h"

#include <string>

namespace col::dds {

using RC = eprosima::fastrtps::types::ReturnCode_t;

const char* ReturnCodeName(const RC& code) {
  switch (code()) {
    case RC::RETCODE_OK:
      return "RETCODE_OK";
    case RC::RETCODE_ERROR:
      return "RETCODE_ERROR";
    case RC::RETCODE_UNSUPPORTED:
      return "RETCODE_UNSUPPORTED";
    case RC::RETCODE_BAD_PARAMETER:
      return "RETCODE_BAD_PARAMETER";
    case RC::RETCODE_PRECONDITION_NOT_MET:
      return "RETCODE_PRECONDITION_NOT_MET";
    case RC::RETCODE_OUT_OF_RESOURCES:
      return "RETCODE_OUT_OF_RESOURCES";
    case RC::RETCODE_NOT_ENABLED:
      return "RETCODE_NOT_ENABLED";
    case RC::RETCODE_IMMUTABLE_POLICY:
      return "RETCODE_IMMUTABLE_POLICY";
    case RC::RETCODE_INCONSISTENT_POLICY:
      return "RETCODE_INCONSISTENT_POLICY";
    case RC::RETCODE_ALREADY_DELETED:
      return "RETCODE_ALREADY_DELETED";
    case RC::RETCODE_TIMEOUT:
      return "RETCODE_TIMEOUT";
    case RC::RETCODE_NO_DATA:
      return "RETCODE_NO_DATA";
    case RC::RETCODE_ILLEGAL_OPERATION:
      return "RETCODE_ILLEGAL_OPERATION";
    case RC::RETCODE_NOT_ALLOWED_BY_SECURITY:
      return "RETCODE_NOT_ALLOWED_BY_SECURITY";
  }
  return "RETCODE_<unknown>";
}

Status FromReturnCode(const RC& code, std::string_view what) {
  if (code == RC::RETCODE_OK) return Status::Ok();
  std::string message = std::string(what) + ": DDS returned " + ReturnCodeName(code);
  switch (code()) {
    case RC::RETCODE_TIMEOUT:
      return DeadlineExceeded(std::move(message));
    case RC::RETCODE_NO_DATA:
      return NotFound(std::move(message));
    case RC::RETCODE_OUT_OF_RESOURCES:
      return ResourceExhausted(std::move(message));
    case RC::RETCODE_BAD_PARAMETER:
    case RC::RETCODE_INCONSISTENT_POLICY:
    case RC::RETCODE_IMMUTABLE_POLICY:
      return InvalidArgument(std::move(message));
    case RC::RETCODE_PRECONDITION_NOT_MET:
    case RC::RETCODE_NOT_ENABLED:
    case RC::RETCODE_ALREADY_DELETED:
    case RC::RETCODE_ILLEGAL_OPERATION:
    case RC::RETCODE_NOT_ALLOWED_BY_SECURITY:
      return FailedPrecondition(std::move(message));
    default:
      return Internal(std::move(message));
  }
}

}  // namespace col::dds
