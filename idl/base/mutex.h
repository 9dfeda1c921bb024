// col::Mutex and col::MutexLock: std::mutex and a scoped lock with clang's
// thread-safety annotations (libstdc++'s std::mutex carries none), so members
// marked COL_GUARDED_BY(mu_) are checked by clang -Wthread-safety
// (deploy/tsa-check.sh). Under GCC they compile to a std::mutex and a
// std::unique_lock and nothing else.
//
// A Mutex is safe for concurrent use, like the std::mutex it wraps. A MutexLock
// is not thread-safe: one owner, the scope that made it.
//
// Condition variables: wait through MutexLock::Wait / WaitUntil / WaitFor on a
// std::condition_variable. They release the mutex while blocked and hold it again
// on return, which is what the analysis assumes (it treats the lock as held
// throughout). A predicate that reads guarded members says so:
//   lock.Wait(cv_, [&]() COL_REQUIRES(mu_) { return ready_; });
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <utility>

#include "idl/base/thread_annotations.h"

namespace col {

class COL_CAPABILITY("mutex") Mutex {
 public:
  Mutex() = default;
  Mutex(const Mutex&) = delete;
  Mutex& operator=(const Mutex&) = delete;

  // Blocks until this thread holds the mutex. REQUIRES: not held by this thread.
  void Lock() COL_ACQUIRE() { mu_.lock(); }
  // REQUIRES: held by this thread.
  void Unlock() COL_RELEASE() { mu_.unlock(); }

 private:
  friend class MutexLock;
  std::mutex mu_;
};

// Holds `*mu` from construction to destruction (or to Unlock).
class COL_SCOPED_CAPABILITY MutexLock {
 public:
  explicit MutexLock(Mutex* mu) COL_ACQUIRE(mu) : lock_(mu->mu_) {}
  ~MutexLock() COL_RELEASE() {}
  MutexLock(const MutexLock&) = delete;
  MutexLock& operator=(const MutexLock&) = delete;

  // Lets go of the mutex before the end of the scope. REQUIRES: held.
  void Unlock() COL_RELEASE() { lock_.unlock(); }

  // std::condition_variable's wait, wait_until and wait_for on this lock. REQUIRES: held.
  template <typename Predicate>
  void Wait(std::condition_variable& cv, Predicate ready) {
    cv.wait(lock_, std::move(ready));
  }
  // False when `deadline` passed with ready() still false.
  template <typename Clock, typename Duration, typename Predicate>
  bool WaitUntil(std::condition_variable& cv,
                 const std::chrono::time_point<Clock, Duration>& deadline, Predicate ready) {
    return cv.wait_until(lock_, deadline, std::move(ready));
  }
  // False when `timeout` passed with ready() still false.
  template <typename Rep, typename Period, typename Predicate>
  bool WaitFor(std::condition_variable& cv, const std::chrono::duration<Rep, Period>& timeout,
               Predicate ready) {
    return cv.wait_for(lock_, timeout, std::move(ready));
  }

 private:
  std::unique_lock<std::mutex> lock_;
};

}  // namespace col
