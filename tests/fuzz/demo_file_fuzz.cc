// libFuzzer target: the demonstration-file loader (envsim/demo_file.h
// ReadDemoFile), as col-replay and col-train call it: the input is the file,
// read once without an expected spec and once against LunarLanderContinuous's.
// Every episode it returns must pass ValidateDemoEpisode.
#include <cstdint>
#include <cstdlib>

#include "envsim/demo_file.h"
#include "tests/fuzz/fuzz_util.h"

namespace {

const col::EnvironmentSpec& LanderSpec() {
  static const col::EnvironmentSpec* spec = [] {
    auto env = col::envsim::MakeEnvironment("lunar-lander-continuous");
    if (!env.ok()) std::abort();
    return new col::EnvironmentSpec((*env)->spec());
  }();
  return *spec;
}

void Check(const col::Result<col::envsim::DemoFile>& file) {
  if (!file.ok()) return;
  for (const col::DemoEpisode& e : file->episodes) {
    if (!col::envsim::ValidateDemoEpisode(e, file->header.env()).ok()) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  col::fuzz::QuietLogging();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static col::fuzz::FuzzFile file("demos.pb");
  const std::string& path = file.Write(data, size);
  Check(col::envsim::ReadDemoFile(path));
  Check(col::envsim::ReadDemoFile(path, &LanderSpec()));
  return 0;
}
