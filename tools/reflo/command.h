// Subcommand registry of the `reflo` executable. A subcommand is one
// cmd_<name>.cc file:
//
//   static int RunLocalize() { ... return exit_status; }
//   REFLO_COMMAND(localize, "scan log + map -> pose CSV",
//                 {"map", "scans", "poses_out"}, RunLocalize);
//
// The flag list names the flags the subcommand accepts (defined with gflags,
// shared ones in common_flags.cc); main() refuses any other flag with exit 2.
#ifndef REFLO_TOOLS_COMMAND_H_
#define REFLO_TOOLS_COMMAND_H_

#include <string>
#include <vector>

#include "reflo/common/status.h"

namespace reflo::cli {

using CommandFn = int (*)();

struct Command {
  std::string name;
  std::string help;
  std::vector<std::string> flags;
  CommandFn run = nullptr;
  // Set for a subcommand built as its own executable beside `reflo` (refine,
  // so that the vehicle's binary carries no Ceres): main() execs it with the
  // unchanged arguments instead of parsing them.
  std::string executable;
};

std::vector<Command>& Registry();

struct CommandRegistrar {
  CommandRegistrar(const char* name, const char* help, std::vector<std::string> flags, CommandFn run) {
    Registry().push_back(Command{name, help, std::move(flags), run, {}});
  }
};

// Registers a subcommand that lives in `executable`, beside this one.
struct ExternalCommandRegistrar {
  ExternalCommandRegistrar(const char* name, const char* help, const char* executable) {
    Registry().push_back(Command{name, help, {}, nullptr, executable});
  }
};

// Prints "reflo <command>: <message>" on stderr and returns the exit status
// for the status (interfaces.md section 1: 2 bad usage/input, 1 otherwise).
int Fail(const std::string& command, const Status& status);
// For bad flag values: prints the message and returns 2.
int UsageError(const std::string& command, const std::string& message);
// True when the flag was given on the command line.
bool FlagGiven(const char* name);

// A command whose flag list contains kPositionalArgs also accepts arguments
// that are not flags (e.g. `reflo can-decode FILE`); main() collects them here.
constexpr const char kPositionalArgs[] = "@args";
std::vector<std::string>& PositionalArgs();

}  // namespace reflo::cli

#define REFLO_COMMAND_CONCAT_(a, b) a##b
// Variadic so that the braced flag list's commas pass through: (name, help, {flags...}, fn).
#define REFLO_COMMAND(name, help, ...) \
  static ::reflo::cli::CommandRegistrar REFLO_COMMAND_CONCAT_(reflo_command_, name)(#name, help, __VA_ARGS__)

#endif  // REFLO_TOOLS_COMMAND_H_
