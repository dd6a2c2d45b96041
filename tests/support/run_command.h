// Runs a shell command the way a user would and captures its exit code and output (stdout and
// stderr together), for tests of the executables.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace perch::testing {

struct CommandResult {
  int exit_code = -1;  // -1: could not start, or killed by a signal
  std::string output;
};

inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) result.output.append(buffer, n);
  const int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace perch::testing
