// Runs this same executable with another subcommand and captures its output.
// `reflo demo` chains the real subcommands this way, so that the demo
// exercises exactly what a user would type.
#ifndef REFLO_TOOLS_SUBPROCESS_H_
#define REFLO_TOOLS_SUBPROCESS_H_

#include <string>
#include <vector>

namespace reflo::cli {

struct SubprocessResult {
  int exit_code = -1;  // -1: could not start or killed by a signal
  std::string out;     // stdout
  std::string err;     // stderr
};

// Runs /proc/self/exe with args (args[0] is the subcommand).
SubprocessResult RunSelf(const std::vector<std::string>& args);

// Replaces this process with `executable` from the folder of this one, with
// the same arguments. Returns (exit status 1, after a message) only when that fails.
int ExecSibling(const std::string& executable, int argc, char** argv);

// True when this build of reflo has the subcommand.
bool HasCommand(const std::string& name);

}  // namespace reflo::cli

#endif  // REFLO_TOOLS_SUBPROCESS_H_
