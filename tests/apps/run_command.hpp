#pragma once
// Runs the gearvib program with arguments and captures its exit status and output.
#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace gearvib::test {

struct CommandResult {
  int status = -1;
  std::string output;  // stdout and stderr together
};

/// Runs a shell command line (stderr joined to stdout).
inline CommandResult run_command(const std::string& line) {
  const std::string command = line + " 2>&1";
  CommandResult r;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return r;
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) r.output.append(buffer, n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CommandResult run_gearvib(const std::string& arguments) {
  return run_command(std::string(GEARVIB_EXECUTABLE) + " " + arguments);
}

}  // namespace gearvib::test
