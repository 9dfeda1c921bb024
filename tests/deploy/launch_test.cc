// col-launch's pieces without DDS: the --discovery-server address parser, the
// profile rendering through deploy/netns/dds-profile.sh, and the supervisor stopping
// a child's whole process group (what a wrapper such as `fastdds discovery` leaves
// running when only its own PID is signalled).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "deploy/launch/discovery_server.h"
#include "deploy/launch/supervisor.h"
#include "idl/base/main_runner.h"

namespace col::launch {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A process that is gone or a zombie nobody reaped yet (dead either way).
bool Dead(pid_t pid) {
  if (::kill(pid, 0) != 0) return true;
  const std::string stat = ReadFile("/proc/" + std::to_string(pid) + "/stat");
  const size_t paren = stat.rfind(')');
  return paren == std::string::npos || (paren + 2 < stat.size() && stat[paren + 2] == 'Z');
}

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/col-launch-test.XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

TEST(DiscoveryServerAddressTest, ParsesAddressAndOptionalPort) {
  auto a = ParseDiscoveryServerAddress("10.0.0.5");
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(a->address, "10.0.0.5");
  EXPECT_EQ(a->port, 11811);
  auto b = ParseDiscoveryServerAddress("127.0.0.1:14520");
  ASSERT_TRUE(b.ok()) << b.status().ToString();
  EXPECT_EQ(b->port, 14520);
  EXPECT_EQ(b->ToString(), "127.0.0.1:14520");
}

TEST(DiscoveryServerAddressTest, RefusesWhatClientsCannotBePointedAt) {
  for (const char* bad : {"", "server.local", "10.0.0", "0.0.0.0", "10.0.0.5:", "10.0.0.5:0",
                          "10.0.0.5:65536", "10.0.0.5:11811x", "10.0.0.5:-1"}) {
    auto r = ParseDiscoveryServerAddress(bad);
    EXPECT_FALSE(r.ok()) << bad;
    if (!r.ok()) {
      EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << bad;
      EXPECT_NE(r.status().message().find("--discovery-server"), std::string::npos) << bad;
    }
  }
}

TEST(DiscoveryServerTest, RendersTheClientProfileAndTheServerCommand) {
  const char* src = std::getenv("COL_SOURCE_DIR");
  ASSERT_NE(src, nullptr) << "COL_SOURCE_DIR must point at the source tree";
  Result<DiscoveryServerFiles> files = FindDiscoveryServerFiles("/nonexistent", src);
  if (!files.ok()) {
    // Only fast-discovery-server may be missing (fastdds-tools not installed).
    ASSERT_NE(files.status().message().find("fast-discovery-server"), std::string::npos)
        << files.status().ToString();
    GTEST_FAIL() << files.status().ToString();
  }
  TempDir dir;
  const std::string out = dir.path() + "/ds.xml";
  auto server = ParseDiscoveryServerAddress("127.0.0.1:14999");
  ASSERT_TRUE(server.ok());
  ASSERT_TRUE(RenderDiscoveryServerProfile(*files, *server, out).ok());
  const std::string xml = ReadFile(out);
  EXPECT_NE(xml.find("<address>127.0.0.1</address><!-- COL_DS_ADDRESS -->"), std::string::npos);
  EXPECT_NE(xml.find("<port>14999</port><!-- COL_DS_PORT -->"), std::string::npos);
  EXPECT_NE(xml.find("<address>127.0.0.1</address><!-- COL_DDS_INTERFACE -->"), std::string::npos);

  const ChildSpec s = DiscoveryServerChild(*files, *server, out, dir.path() + "/server.log");
  EXPECT_EQ(fs::path(s.binary).filename(), "fast-discovery-server");
  const std::vector<std::string> want = {"-i", "0",     "-l", "127.0.0.1",
                                         "-p", "14999", "-x", "discovery-server-process@" + out};
  EXPECT_EQ(s.args, want);
  EXPECT_TRUE(s.restart_on_crash);
}

TEST(DiscoveryServerTest, RenderFailureIsAnError) {
  const char* src = std::getenv("COL_SOURCE_DIR");
  ASSERT_NE(src, nullptr);
  DiscoveryServerFiles files;
  files.server_binary = "/bin/true";
  files.render_script = std::string(src) + "/deploy/netns/dds-profile.sh";
  TempDir dir;
  // The renderer refuses an interface that is neither an address nor a device.
  DiscoveryServerAddress bad{"no-such-interface", 11811};
  Status s = RenderDiscoveryServerProfile(files, bad, dir.path() + "/ds.xml");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kFailedPrecondition);
}

// The wrapper case: a child that runs its real work as a second process. Stop()
// must end both, although only the first is the supervisor's own child.
TEST(SupervisorTest, StopEndsTheChildsWholeProcessGroup) {
  TempDir dir;
  const std::string pid_file = dir.path() + "/grandchild.pid";
  Supervisor sup({});
  ChildSpec spec;
  spec.name = "wrapper";
  spec.binary = "/bin/sh";
  // The shell ignores SIGTERM (as a wrapper that only forwards it would), the
  // grandchild does not.
  spec.args = {"-c", "trap '' TERM; sleep 300 & echo $! > " + pid_file + "; wait"};
  spec.log_path = dir.path() + "/wrapper.log";
  ASSERT_TRUE(sup.Start(spec).ok());
  pid_t grandchild = -1;
  for (int i = 0; i < 500 && grandchild <= 0; ++i) {
    const std::string text = ReadFile(pid_file);
    if (!text.empty() && text.back() == '\n') grandchild = std::atoi(text.c_str());
    if (grandchild <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(grandchild, 0) << "the wrapper did not start its child";
  const pid_t wrapper = sup.Pid("wrapper");
  EXPECT_EQ(::getpgid(grandchild), wrapper) << "the grandchild is not in the child's group";
  ASSERT_FALSE(Dead(grandchild));

  sup.Stop({"wrapper"}, std::chrono::milliseconds(2000));
  EXPECT_FALSE(sup.Running("wrapper"));
  EXPECT_TRUE(Dead(wrapper)) << "the wrapper (pid " << wrapper << ") survived Stop";
  for (int i = 0; i < 100 && !Dead(grandchild); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(Dead(grandchild)) << "pid " << grandchild << " outlived its group's Stop";
}

// Polls until `name` exits for good (or 20 s pass).
std::vector<Supervisor::Exit> PollUntilExit(Supervisor& sup) {
  for (int i = 0; i < 2000; ++i) {
    std::vector<Supervisor::Exit> out = sup.Poll();
    if (!out.empty()) return out;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return {};
}

ChildSpec FailingChild(const TempDir& dir, int code) {
  ChildSpec spec;
  spec.name = "failing";
  spec.binary = "/bin/sh";
  // A log record, then the failure as RunMain prints it.
  spec.args = {"-c",
               "echo '[2026-12-17 10:00:00.000] [failing] [info] starting'; "
               "echo 'failing: demos.pb: no such demonstration file' >&2; exit " +
                   std::to_string(code)};
  spec.log_path = dir.path() + "/failing.log";
  spec.restart_on_crash = true;
  spec.max_restarts = 10;
  return spec;
}

// A child that cannot start (a missing file) fails the same way each time: it is
// restarted once, not ten times, and its printed failure comes back with the exit.
TEST(SupervisorTest, AChildFailingTwiceAtStartIsNotRestartedAgain) {
  TempDir dir;
  Supervisor sup({});
  ASSERT_TRUE(sup.Start(FailingChild(dir, 1)).ok());
  const auto exits = PollUntilExit(sup);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].exit_code, 1);
  EXPECT_EQ(exits[0].last_error, "failing: demos.pb: no such demonstration file");
  EXPECT_EQ(sup.Restarts("failing"), 1);
  EXPECT_FALSE(sup.Running("failing"));
}

TEST(SupervisorTest, ExitTwoIsARefusedConfigAndNeverRestarted) {
  TempDir dir;
  Supervisor sup({});
  ASSERT_TRUE(sup.Start(FailingChild(dir, kExitUsage)).ok());
  const auto exits = PollUntilExit(sup);
  ASSERT_EQ(exits.size(), 1u);
  EXPECT_EQ(exits[0].exit_code, kExitUsage);
  EXPECT_EQ(sup.Restarts("failing"), 0);
}

// Kills are not failures to start: a child SIGKILLed right after each start is
// restarted every time (service_kill_test kills the replay within seconds).
TEST(SupervisorTest, AChildKilledSoonAfterItsStartIsStillRestarted) {
  TempDir dir;
  Supervisor sup({});
  ChildSpec spec;
  spec.name = "sleeper";
  spec.binary = "/bin/sleep";
  spec.args = {"300"};
  spec.log_path = dir.path() + "/sleeper.log";
  spec.restart_on_crash = true;
  spec.max_restarts = 3;
  ASSERT_TRUE(sup.Start(spec).ok());
  for (int kill = 1; kill <= 3; ++kill) {
    const pid_t pid = sup.Pid("sleeper");
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    for (int i = 0; i < 500 && sup.Pid("sleeper") == pid; ++i) {
      EXPECT_TRUE(sup.Poll().empty());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    EXPECT_EQ(sup.Restarts("sleeper"), kill);
    EXPECT_TRUE(sup.Running("sleeper"));
  }
  sup.Stop({"sleeper"}, std::chrono::milliseconds(2000));
}

}  // namespace
}  // namespace col::launch
