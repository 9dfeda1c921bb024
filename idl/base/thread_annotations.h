// Clang thread-safety annotations behind col's own macros, so what a mutex
// guards is checked by a compiler (clang -Wthread-safety, deploy/tsa-check.sh)
// instead of stated in a comment. Under GCC, the normal build, every macro
// expands to nothing. The macros only describe locking; they change no code.
//
// Annotate with the capability a member needs (col::Mutex in idl/base/mutex.h):
//   int count_ COL_GUARDED_BY(mu_) = 0;
//   void AddLocked(int n) COL_REQUIRES(mu_);
// https://clang.llvm.org/docs/ThreadSafetyAnalysis.html has the full semantics.
#pragma once

#if defined(__clang__)
#define COL_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define COL_THREAD_ANNOTATION(x)
#endif

// A type that is a lock (col::Mutex); `x` names the kind in messages ("mutex").
#define COL_CAPABILITY(x) COL_THREAD_ANNOTATION(capability(x))
// An RAII type that holds a capability for its lifetime (col::MutexLock).
#define COL_SCOPED_CAPABILITY COL_THREAD_ANNOTATION(scoped_lockable)
// A member read or written only with mutex `x` held.
#define COL_GUARDED_BY(x) COL_THREAD_ANNOTATION(guarded_by(x))
// A pointer member whose pointee is read or written only with `x` held.
#define COL_PT_GUARDED_BY(x) COL_THREAD_ANNOTATION(pt_guarded_by(x))
// A function called only with these capabilities held (leveldb's "REQUIRES: mu_ held").
#define COL_REQUIRES(...) COL_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
// A function called only without these capabilities held (it takes them itself).
#define COL_EXCLUDES(...) COL_THREAD_ANNOTATION(locks_excluded(__VA_ARGS__))
// A function that takes / lets go of the capabilities (no argument: `this`).
#define COL_ACQUIRE(...) COL_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define COL_RELEASE(...) COL_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
// Turns the analysis off for one function. The last resort: say why next to it.
#define COL_NO_THREAD_SAFETY_ANALYSIS COL_THREAD_ANNOTATION(no_thread_safety_analysis)
