// Starts service binaries as child processes and keeps them on a short leash:
// reads each child's "listening on HOST:PORT" line, waits for its health to be
// SERVING, reports children that died, and stops them all (SIGTERM, then
// SIGKILL) when asked, when the Supervisor is destroyed, or — through
// PR_SET_PDEATHSIG — when the parent process dies.
//
// Thread safety: not thread-safe; use one Supervisor from one thread. Children
// are tied to the thread that started them (PR_SET_PDEATHSIG), so start them
// from a thread that lives as long as they should.
#ifndef SIMCOV_SERVICES_COMMON_SUPERVISOR_H_
#define SIMCOV_SERVICES_COMMON_SUPERVISOR_H_

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace simcov::rpc {

struct ChildSpec {
  std::string name;                        // for messages and log files
  std::string binary;                      // path, or a name next to ours
  std::vector<std::string> args;           // argv[1..]
  std::map<std::string, std::string> env;  // added to the parent's env
  std::chrono::milliseconds ready_timeout{15000};  // listening + SERVING
  bool wait_for_health = true;  // false: only wait for the listening line
  // false: a client process (an agent); Start returns "" once it is forked.
  bool is_server = true;
};

struct ChildExit {
  std::string name;
  pid_t pid = 0;
  int exit_code = -1;       // -1 when killed by a signal
  int signal = 0;           // the signal that ended it, or 0
  std::string stderr_tail;  // last lines it wrote to stderr
  std::string Describe() const;
};

// CPU time a reaped child used over its whole life (getrusage of wait4).
struct ChildUsage {
  std::string name;
  double user_s = 0;    // seconds in user mode
  double system_s = 0;  // seconds in the kernel
};

class Supervisor {
 public:
  // Child stdout/stderr go to files in `log_dir` (created if missing);
  // "" picks a fresh directory under $TMPDIR.
  explicit Supervisor(std::string log_dir = "");
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Starts `spec` and returns the address it listens on once it is ready.
  // On failure the child is stopped and the error names the binary and
  // quotes its stderr tail.
  absl::StatusOr<std::string> Start(const ChildSpec& spec);

  // Children that exited since the last call (reaped, with their stderr).
  std::vector<ChildExit> PollExited();

  // OK while every started child runs; else names the first that died.
  absl::Status CheckAlive();

  // SIGTERM to every child, SIGKILL to those still running after `grace`;
  // reaps them all. Idempotent.
  void StopAll(
      std::chrono::milliseconds grace = std::chrono::milliseconds(2000));

  // Pids and names of children that are still running (not yet reaped).
  std::vector<pid_t> RunningPids() const;
  std::vector<std::string> RunningNames() const;
  const std::string& log_dir() const { return log_dir_; }
  // CPU time of every child reaped so far, in the order they were reaped.
  const std::vector<ChildUsage>& usage() const { return usage_; }

 private:
  struct Child {
    std::string name;
    pid_t pid = 0;
    std::string out_path, err_path;
  };
  ChildExit Reaped(const Child& child, int wait_status) const;
  // wait4 on one child; records its CPU time when it was reaped. Returns
  // true then, with its wait status in `status`.
  bool Reap(const Child& child, int options, int* status);

  std::string log_dir_;
  int starts_ = 0;  // numbers the log files of each start
  std::vector<Child> running_;
  std::vector<ChildExit> exited_;  // reaped but not yet reported
  std::vector<ChildUsage> usage_;
};

// Resolves a simcov binary by name: $SIMCOV_BIN_DIR, then the directory of
// the running executable, then $PATH. Returns `name` unchanged if it already
// contains a '/'.
std::string FindBinary(const std::string& name);

// The last `max_lines` lines of a text file ("" if unreadable).
std::string TailOfFile(const std::string& path, int max_lines = 20);

}  // namespace simcov::rpc

#endif  // SIMCOV_SERVICES_COMMON_SUPERVISOR_H_
