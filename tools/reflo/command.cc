#include "command.h"

#include <cstdio>

#include <gflags/gflags.h>

namespace reflo::cli {

std::vector<Command>& Registry() {
  static std::vector<Command> registry;
  return registry;
}

int Fail(const std::string& command, const Status& status) {
  std::fprintf(stderr, "reflo %s: %s\n", command.c_str(), status.message().c_str());
  const int code = status.ExitCode();
  return code == 0 ? 1 : code;
}

int UsageError(const std::string& command, const std::string& message) {
  std::fprintf(stderr, "reflo %s: %s\n", command.c_str(), message.c_str());
  return 2;
}

std::vector<std::string>& PositionalArgs() {
  static std::vector<std::string> args;
  return args;
}

bool FlagGiven(const char* name) {
  gflags::CommandLineFlagInfo info;
  return gflags::GetCommandLineFlagInfo(name, &info) && !info.is_default;
}

}  // namespace reflo::cli
