#include "idl/base/signals.h"

#include <unistd.h>

#include <csignal>

namespace col {
namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};

void OnSignal(int sig) {
  if (g_stop.exchange(true)) {
    if (sig == SIGINT) _exit(130);
    return;
  }
  g_signal.store(sig);
}

}  // namespace

const std::atomic<bool>& InstallStopSignals() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return g_stop;
}

int StopSignal() { return g_signal.load(); }

}  // namespace col
