// Runs the `reflo` binary under test (REFLO_BINARY, set by reflo_add_test) as
// a user would, for the command-line tests of every module.
#ifndef REFLO_TESTS_REFLO_CLI_H_
#define REFLO_TESTS_REFLO_CLI_H_

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace reflo::testing {

struct CliRun {
  int exit_code = -1;   // -1: did not exit normally (or could not start)
  std::string output;   // stdout, and stderr unless dropped
};

// `reflo ARGS` through the shell; stderr is merged into output, or dropped
// (stdout only) with merge_stderr false.
inline CliRun RunReflo(const std::string& args, bool merge_stderr = true) {
  const std::string cmd = std::string(REFLO_BINARY) + " " + args + (merge_stderr ? " 2>&1" : " 2>/dev/null");
  CliRun run;
  std::FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return run;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), pipe)) > 0) run.output.append(buf, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

}  // namespace reflo::testing

#endif  // REFLO_TESTS_REFLO_CLI_H_
