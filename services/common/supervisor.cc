#include "services/common/supervisor.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "services/common/client.h"

namespace simcov::rpc {
namespace fs = std::filesystem;
namespace {

constexpr char kListeningPrefix[] = "listening on ";

// Reads the first "listening on HOST:PORT" line of `path`, or "".
std::string ReadListeningLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(kListeningPrefix, 0) == 0 && in.good()) {
      return line.substr(sizeof(kListeningPrefix) - 1);
    }
  }
  return "";
}

bool IsExecutable(const std::string& path) {
  return access(path.c_str(), X_OK) == 0 && !fs::is_directory(path);
}

}  // namespace

std::string ChildExit::Describe() const {
  std::string how = signal != 0 ? absl::StrCat("killed by signal ", signal)
                                : absl::StrCat("exited with code ", exit_code);
  std::string out = absl::StrCat(name, " (pid ", pid, ") ", how);
  if (!stderr_tail.empty()) absl::StrAppend(&out, "; stderr:\n", stderr_tail);
  return out;
}

std::string TailOfFile(const std::string& path, int max_lines) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > max_lines) lines.pop_front();
  }
  return absl::StrJoin(lines, "\n");
}

std::string FindBinary(const std::string& name) {
  if (name.find('/') != std::string::npos) return name;
  if (const char* dir = std::getenv("SIMCOV_BIN_DIR"); dir && *dir) {
    const std::string candidate = absl::StrCat(dir, "/", name);
    if (IsExecutable(candidate)) return candidate;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::string candidate = (self.parent_path() / name).string();
    if (IsExecutable(candidate)) return candidate;
  }
  if (const char* path = std::getenv("PATH")) {
    for (absl::string_view dir : absl::StrSplit(path, ':')) {
      const std::string candidate = absl::StrCat(dir, "/", name);
      if (!dir.empty() && IsExecutable(candidate)) return candidate;
    }
  }
  return name;
}

Supervisor::Supervisor(std::string log_dir) : log_dir_(std::move(log_dir)) {
  if (log_dir_.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ =
        absl::StrCat(tmp && *tmp ? tmp : "/tmp", "/simcov-logs-XXXXXX");
    if (mkdtemp(templ.data()) != nullptr) log_dir_ = templ;
  } else {
    std::error_code ec;
    fs::create_directories(log_dir_, ec);
  }
}

Supervisor::~Supervisor() { StopAll(); }

absl::StatusOr<std::string> Supervisor::Start(const ChildSpec& spec) {
  const std::string binary = FindBinary(spec.binary);
  if (!IsExecutable(binary)) {
    return absl::NotFoundError(
        absl::StrCat(spec.name, ": binary '", spec.binary, "' not found"));
  }
  Child child;
  child.name = spec.name;
  // A fresh pair of files per start; created here, before the fork, so the
  // listening line read below cannot come from an earlier run.
  const std::string stem =
      absl::StrCat(log_dir_, "/", spec.name, "-", ++starts_);
  child.out_path = stem + ".out";
  child.err_path = stem + ".err";
  for (const std::string& path : {child.out_path, child.err_path}) {
    const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) {
      return absl::InternalError(absl::StrCat(
          spec.name, ": cannot create ", path, ": ", std::strerror(errno)));
    }
    close(fd);
  }

  std::vector<std::string> argv_storage = {binary};
  argv_storage.insert(argv_storage.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);

  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    return absl::InternalError(
        absl::StrCat(spec.name, ": fork failed: ", std::strerror(errno)));
  }
  if (pid == 0) {
    // Child: die with the parent, write to the log files, exec.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    setpgid(0, 0);
    const int out = open(child.out_path.c_str(), O_WRONLY | O_CLOEXEC);
    const int err = open(child.err_path.c_str(), O_WRONLY | O_CLOEXEC);
    if (out < 0 || err < 0) _exit(126);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    for (const auto& [key, value] : spec.env) {
      setenv(key.c_str(), value.c_str(), 1);
    }
    execv(binary.c_str(), argv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", binary.c_str(),
                 std::strerror(errno));
    _exit(127);
  }
  child.pid = pid;
  running_.push_back(child);

  auto fail = [&](const std::string& why) -> absl::Status {
    // Collect what it said before stopping it.
    for (size_t i = 0; i < running_.size(); ++i) {
      if (running_[i].pid != pid) continue;
      kill(pid, SIGKILL);
      int status = 0;
      Reap(running_[i], 0, &status);
      running_.erase(running_.begin() + i);
      break;
    }
    std::string tail = TailOfFile(child.err_path);
    return absl::UnavailableError(
        absl::StrCat(spec.name, " (", binary, "): ", why,
                     tail.empty() ? "" : absl::StrCat("; stderr:\n", tail)));
  };

  if (!spec.is_server) return std::string();
  const auto give_up = std::chrono::steady_clock::now() + spec.ready_timeout;
  std::string address;
  while (address.empty()) {
    int status = 0;
    if (Reap(child, WNOHANG, &status)) {
      for (size_t i = 0; i < running_.size(); ++i) {
        if (running_[i].pid == pid) running_.erase(running_.begin() + i);
      }
      const ChildExit exit = Reaped(child, status);
      return absl::UnavailableError(
          absl::StrCat("exited before it was ready: ", exit.Describe()));
    }
    address = ReadListeningLine(child.out_path);
    if (!address.empty()) break;
    if (std::chrono::steady_clock::now() > give_up) {
      return fail(absl::StrCat("no 'listening on' line within ",
                               spec.ready_timeout.count(), " ms"));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (spec.wait_for_health) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        give_up - std::chrono::steady_clock::now());
    absl::Status healthy = WaitForServing(
        MakeChannel(address), std::max(left, std::chrono::milliseconds(100)));
    if (!healthy.ok()) return fail(std::string(healthy.message()));
  }
  return address;
}

bool Supervisor::Reap(const Child& child, int options, int* status) {
  struct rusage usage {};
  if (wait4(child.pid, status, options, &usage) != child.pid) return false;
  auto seconds = [](const timeval& t) { return t.tv_sec + 1e-6 * t.tv_usec; };
  usage_.push_back(
      {child.name, seconds(usage.ru_utime), seconds(usage.ru_stime)});
  return true;
}

ChildExit Supervisor::Reaped(const Child& child, int wait_status) const {
  ChildExit exit;
  exit.name = child.name;
  exit.pid = child.pid;
  if (WIFEXITED(wait_status)) exit.exit_code = WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) exit.signal = WTERMSIG(wait_status);
  exit.stderr_tail = TailOfFile(child.err_path);
  return exit;
}

std::vector<ChildExit> Supervisor::PollExited() {
  for (size_t i = 0; i < running_.size();) {
    int status = 0;
    if (Reap(running_[i], WNOHANG, &status)) {
      exited_.push_back(Reaped(running_[i], status));
      running_.erase(running_.begin() + i);
    } else {
      ++i;
    }
  }
  std::vector<ChildExit> out;
  out.swap(exited_);
  return out;
}

absl::Status Supervisor::CheckAlive() {
  std::vector<ChildExit> gone = PollExited();
  if (gone.empty()) return absl::OkStatus();
  exited_ = gone;  // keep them for PollExited
  return absl::UnavailableError(gone.front().Describe());
}

void Supervisor::StopAll(std::chrono::milliseconds grace) {
  for (const Child& child : running_) kill(child.pid, SIGTERM);
  const auto give_up = std::chrono::steady_clock::now() + grace;
  while (!running_.empty()) {
    for (size_t i = 0; i < running_.size();) {
      int status = 0;
      if (Reap(running_[i], WNOHANG, &status)) {
        running_.erase(running_.begin() + i);
      } else {
        ++i;
      }
    }
    if (running_.empty()) break;
    if (std::chrono::steady_clock::now() > give_up) {
      for (const Child& child : running_) {
        kill(child.pid, SIGKILL);
        int status = 0;
        Reap(child, 0, &status);
      }
      running_.clear();
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::vector<std::string> Supervisor::RunningNames() const {
  std::vector<std::string> names;
  for (const Child& child : running_) names.push_back(child.name);
  return names;
}

std::vector<pid_t> Supervisor::RunningPids() const {
  std::vector<pid_t> pids;
  for (const Child& child : running_) pids.push_back(child.pid);
  return pids;
}

}  // namespace simcov::rpc
