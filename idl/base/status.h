// col's one error model: Status for operations that can fail, Result<T> for
// operations that produce a value or fail. Recoverable failures (bad input from
// a file or the wire, a refused config, a DDS error) are values of these types;
// programmer errors are assertions (COL_CHECK).
//
// Status and Result are plain values: not thread-safe to mutate concurrently,
// safe to copy and move between threads.
#pragma once

#include <cassert>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace col {

// What kind of failure a Status carries. Callers branch on the code; people read
// the message.
enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // bad flag, config field, or input value
  kNotFound,            // a file, name or id that does not exist
  kAlreadyExists,       // creating something that is already there
  kFailedPrecondition,  // the system is not in a state to do this (e.g. spec mismatch)
  kOutOfRange,          // an index or size beyond its bound
  kDataLoss,            // a truncated or corrupt file or message
  kResourceExhausted,   // a buffer, queue or history is full
  kDeadlineExceeded,    // a wait timed out
  kUnavailable,         // a peer or transport is not reachable (retry may help)
  kCancelled,           // stopped by shutdown
  kInternal,            // a library we call failed in a way we did not expect
};

// Name of a code, e.g. "INVALID_ARGUMENT".
const char* StatusCodeName(StatusCode code);

// The result of an operation that can fail. An ok Status has an empty message.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "INVALID_ARGUMENT: demo file has obs dim 6, env expects 8", or "OK".
  std::string ToString() const;

  // Returns a copy whose message is "context: message" (no-op on ok).
  Status WithContext(const std::string& context) const;

  friend bool operator==(const Status& a, const Status& b) {
    return a.code_ == b.code_ && a.message_ == b.message_;
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
inline Status FailedPrecondition(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status OutOfRange(std::string m) { return {StatusCode::kOutOfRange, std::move(m)}; }
inline Status DataLoss(std::string m) { return {StatusCode::kDataLoss, std::move(m)}; }
inline Status ResourceExhausted(std::string m) {
  return {StatusCode::kResourceExhausted, std::move(m)};
}
inline Status DeadlineExceeded(std::string m) {
  return {StatusCode::kDeadlineExceeded, std::move(m)};
}
inline Status Unavailable(std::string m) { return {StatusCode::kUnavailable, std::move(m)}; }
inline Status Cancelled(std::string m) { return {StatusCode::kCancelled, std::move(m)}; }
inline Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

// A value of type T or a non-ok Status. Accessing value() of an error is a
// programmer error (asserts).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}        // NOLINT(google-explicit-constructor)
  Result(Status status) : v_(std::move(status)) {  // NOLINT(google-explicit-constructor)
    assert(!std::get<Status>(v_).ok() && "Result constructed from an ok Status");
  }

  bool ok() const { return std::holds_alternative<T>(v_); }
  // Ok status when a value is held.
  Status status() const { return ok() ? Status::Ok() : std::get<Status>(v_); }

  T& value() & {
    assert(ok());
    return std::get<T>(v_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<T>(v_);
  }
  T&& value() && {
    assert(ok());
    return std::get<T>(std::move(v_));
  }

  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<T, Status> v_;
};

// Crashes loudly with file and line when a programmer invariant does not hold.
// Active in every build type: these guard memory safety, not input validation.
[[noreturn]] void CheckFailed(const char* expr, const char* file, int line, const char* msg);

}  // namespace col

#define COL_CHECK(cond)                                                  \
  do {                                                                   \
    if (!(cond)) ::col::CheckFailed(#cond, __FILE__, __LINE__, nullptr); \
  } while (0)
#define COL_CHECK_MSG(cond, msg)                                     \
  do {                                                               \
    if (!(cond)) ::col::CheckFailed(#cond, __FILE__, __LINE__, msg); \
  } while (0)

#define COL_STATUS_CONCAT_INNER(a, b) a##b
#define COL_STATUS_CONCAT(a, b) COL_STATUS_CONCAT_INNER(a, b)

// Returns from the enclosing function when `expr` (a Status) is not ok.
#define COL_RETURN_IF_ERROR(expr)              \
  do {                                         \
    ::col::Status col_status_ = (expr);        \
    if (!col_status_.ok()) return col_status_; \
  } while (0)

// `COL_ASSIGN_OR_RETURN(auto x, MakeX());` binds the value or returns the error.
#define COL_ASSIGN_OR_RETURN(lhs, expr) \
  COL_ASSIGN_OR_RETURN_IMPL(COL_STATUS_CONCAT(col_result_, __LINE__), lhs, expr)
#define COL_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  if (!tmp.ok()) return tmp.status();             \
  lhs = std::move(tmp).value()
