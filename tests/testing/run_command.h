// Runs a shell command for the cross-process tests and collects its
// standard output and exit code.
#ifndef SIMCOV_TESTS_TESTING_RUN_COMMAND_H_
#define SIMCOV_TESTS_TESTING_RUN_COMMAND_H_

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace simcov::testing {

struct CommandResult {
  int exit_code = -1;  // -1 when it did not exit normally or did not start
  std::string out;     // standard output
};

inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[65536];
  size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) {
    result.out.append(buffer, n);
  }
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace simcov::testing

#endif  // SIMCOV_TESTS_TESTING_RUN_COMMAND_H_
