#include "services/common/supervisor.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace simcov::rpc {
namespace {

// True while `pid` exists and is not a zombie.
bool IsRunning(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_field, comm, state;
  if (!(stat >> pid_field >> comm >> state)) return false;
  return state != "Z" && state != "X";
}

// Pids of live processes whose parent is `parent`.
std::vector<pid_t> ChildrenOf(pid_t parent) {
  std::vector<pid_t> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream status(entry.path() / "status");
    std::string line;
    while (std::getline(status, line)) {
      if (line.rfind("PPid:", 0) == 0) {
        if (std::stoi(line.substr(5)) == parent && IsRunning(std::stoi(name))) {
          out.push_back(std::stoi(name));
        }
        break;
      }
    }
  }
  return out;
}

ChildSpec Testd(const std::string& name, std::vector<std::string> extra = {}) {
  ChildSpec spec;
  spec.name = name;
  spec.binary = "simcov-testd";
  spec.args = {"--log-level", "warn"};
  spec.args.insert(spec.args.end(), extra.begin(), extra.end());
  spec.ready_timeout = std::chrono::seconds(10);
  return spec;
}

TEST(Supervisor, ReportsAKilledChildAndLeavesNoChildBehind) {
  std::vector<pid_t> pids;
  {
    Supervisor supervisor;
    auto a = supervisor.Start(Testd("alpha"));
    auto b = supervisor.Start(Testd("beta"));
    ASSERT_TRUE(a.ok()) << a.status();
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_NE(*a, *b);
    pids = supervisor.RunningPids();
    ASSERT_EQ(pids.size(), 2u);
    EXPECT_TRUE(supervisor.CheckAlive().ok());

    ASSERT_EQ(kill(pids[1], SIGKILL), 0);
    absl::Status alive;
    for (int i = 0; i < 400 && alive.ok(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      alive = supervisor.CheckAlive();
    }
    ASSERT_FALSE(alive.ok());
    EXPECT_NE(alive.message().find("beta"), std::string::npos) << alive;
    EXPECT_NE(alive.message().find("signal 9"), std::string::npos) << alive;
    std::vector<ChildExit> exited = supervisor.PollExited();
    ASSERT_EQ(exited.size(), 1u);
    EXPECT_EQ(exited[0].name, "beta");
    EXPECT_EQ(exited[0].signal, SIGKILL);
    EXPECT_EQ(supervisor.RunningPids(), std::vector<pid_t>{pids[0]});

    supervisor.StopAll();
    EXPECT_TRUE(supervisor.RunningPids().empty());
  }
  for (pid_t pid : pids) EXPECT_FALSE(IsRunning(pid)) << pid;
  EXPECT_TRUE(ChildrenOf(getpid()).empty());
}

TEST(Supervisor, StartFailureNamesTheBinaryAndQuotesItsStderr) {
  Supervisor supervisor;
  auto address = supervisor.Start(Testd("grumpy", {"--fail-at-start"}));
  ASSERT_FALSE(address.ok());
  const std::string message(address.status().message());
  EXPECT_NE(message.find("grumpy"), std::string::npos) << message;
  EXPECT_NE(message.find("code 4"), std::string::npos) << message;
  EXPECT_NE(message.find("refusing to start"), std::string::npos) << message;
  EXPECT_TRUE(supervisor.RunningPids().empty());

  ChildSpec ghost;
  ghost.name = "ghost";
  ghost.binary = "/nonexistent/simcov-x";
  auto missing = supervisor.Start(ghost);
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(absl::IsNotFound(missing.status()));
}

TEST(Supervisor, ChildThatDiesLaterIsReported) {
  Supervisor supervisor;
  auto address = supervisor.Start(Testd("short", {"--exit-after-ms", "300"}));
  ASSERT_TRUE(address.ok()) << address.status();
  std::vector<ChildExit> exited;
  for (int i = 0; i < 600 && exited.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    exited = supervisor.PollExited();
  }
  ASSERT_EQ(exited.size(), 1u);
  EXPECT_EQ(exited[0].exit_code, 3);
  EXPECT_NE(exited[0].stderr_tail.find("exiting after 300 ms"),
            std::string::npos);
}

TEST(Supervisor, ChildrenDieWithTheirParent) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t parent = fork();
  if (parent == 0) {
    // A parent that starts two services and then hangs until killed. No gRPC
    // after fork: wait only for the listening line.
    close(fds[0]);
    Supervisor supervisor;
    for (const char* name : {"orphan-a", "orphan-b"}) {
      ChildSpec spec = Testd(name);
      spec.wait_for_health = false;
      if (!supervisor.Start(spec).ok()) _exit(2);
    }
    for (pid_t pid : supervisor.RunningPids()) {
      [[maybe_unused]] ssize_t n = write(fds[1], &pid, sizeof pid);
    }
    close(fds[1]);
    pause();
    _exit(0);
  }
  close(fds[1]);
  // Whatever fails below, the hanging parent must not outlive the test (it
  // would hold the test's output open and keep its children alive).
  struct KillOnExit {
    pid_t pid;
    ~KillOnExit() {
      if (pid > 0) {
        kill(pid, SIGKILL);
        waitpid(pid, nullptr, 0);
      }
    }
  } guard{parent};
  // The parent writes one pid at a time, so one read may return only the
  // first: read until both have arrived or the pipe closes.
  std::vector<pid_t> grandchildren(2);
  size_t got = 0;
  char* into = reinterpret_cast<char*>(grandchildren.data());
  while (got < sizeof(pid_t) * 2) {
    const ssize_t n = read(fds[0], into + got, sizeof(pid_t) * 2 - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<size_t>(n);
  }
  close(fds[0]);
  ASSERT_EQ(got, sizeof(pid_t) * 2) << "the parent did not start both";
  for (pid_t pid : grandchildren) ASSERT_TRUE(IsRunning(pid));

  ASSERT_EQ(kill(parent, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(parent, &status, 0), parent);
  guard.pid = 0;
  const auto give_up =
      std::chrono::steady_clock::now() + std::chrono::seconds(5);
  bool any = true;
  while (any && std::chrono::steady_clock::now() < give_up) {
    any = IsRunning(grandchildren[0]) || IsRunning(grandchildren[1]);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(any) << "children outlived their parent";
}

}  // namespace
}  // namespace simcov::rpc

namespace simcov::rpc {
namespace {

TEST(Supervisor, ClientProcessesAreStartedWithoutWaiting) {
  Supervisor supervisor;
  ChildSpec spec = Testd("client", {"--exit-after-ms", "200"});
  spec.is_server = false;
  auto started = supervisor.Start(spec);
  ASSERT_TRUE(started.ok()) << started.status();
  EXPECT_EQ(*started, "");
  EXPECT_EQ(supervisor.RunningNames(), std::vector<std::string>{"client"});
  std::vector<ChildExit> exited;
  for (int i = 0; i < 600 && exited.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    exited = supervisor.PollExited();
  }
  ASSERT_EQ(exited.size(), 1u);
  EXPECT_EQ(exited[0].exit_code, 3);
  EXPECT_TRUE(supervisor.RunningNames().empty());
}

TEST(Supervisor, RecordsTheCpuTimeOfEveryReapedChild) {
  Supervisor supervisor;
  // It spins before it listens, so Start returns after the 300 ms.
  ASSERT_TRUE(supervisor.Start(Testd("spinner", {"--spin-ms", "300"})).ok());
  ASSERT_TRUE(supervisor.Start(Testd("idle")).ok());
  EXPECT_TRUE(supervisor.usage().empty());  // nothing reaped yet
  supervisor.StopAll();
  ASSERT_EQ(supervisor.usage().size(), 2u);
  double spinner_cpu = -1, idle_cpu = -1;
  for (const ChildUsage& u : supervisor.usage()) {
    EXPECT_GE(u.user_s, 0);
    EXPECT_GE(u.system_s, 0);
    (u.name == "spinner" ? spinner_cpu : idle_cpu) = u.user_s + u.system_s;
  }
  // 300 ms of wall time in a busy loop; on a loaded machine it gets less of
  // the CPU, but far more than a server that only listened.
  EXPECT_GT(spinner_cpu, 0.05);
  EXPECT_GT(spinner_cpu, idle_cpu);
}

}  // namespace
}  // namespace simcov::rpc
