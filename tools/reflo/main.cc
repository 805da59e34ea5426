// reflo: reflector-landmark localization for AGVs (see README.md).
//
// Flags are parsed here rather than by gflags::ParseCommandLineFlags so that
// an unknown flag, a flag of another subcommand or a bad value is exit 2 with
// one line, as interfaces.md section 1 requires, instead of gflags' exit 1.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "command.h"
#include "subprocess.h"

namespace {

void PrintUsage() {
  std::fprintf(stderr, "usage: reflo <command> [--flag=value ...]\n\ncommands:\n");
  auto commands = reflo::cli::Registry();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& c : commands) std::fprintf(stderr, "  %-12s %s\n", c.name.c_str(), c.help.c_str());
  std::fprintf(stderr, "\n'reflo <command> --help' lists a command's flags.\n");
}

void PrintCommandHelp(const reflo::cli::Command& command) {
  std::fprintf(stdout, "reflo %s: %s\n\nflags:\n", command.name.c_str(), command.help.c_str());
  for (const auto& name : command.flags) {
    gflags::CommandLineFlagInfo info;
    if (!gflags::GetCommandLineFlagInfo(name.c_str(), &info)) continue;
    std::fprintf(stdout, "  --%s (%s, default \"%s\")\n      %s\n", info.name.c_str(), info.type.c_str(),
                 info.default_value.c_str(), info.description.c_str());
  }
}

// glog's own flags are accepted by every subcommand.
bool IsLoggingFlag(const std::string& name) {
  static const char* kNames[] = {"v", "logtostderr", "alsologtostderr", "stderrthreshold", "minloglevel",
                                 "log_dir", "colorlogtostderr"};
  for (const char* n : kNames) {
    if (name == n) return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "help") == 0) {
    PrintUsage();
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  const reflo::cli::Command* command = nullptr;
  for (const auto& c : reflo::cli::Registry()) {
    if (c.name == name) command = &c;
  }
  if (command == nullptr) {
    std::fprintf(stderr, "reflo: unknown command '%s'\n", name.c_str());
    PrintUsage();
    return 2;
  }

  if (!command->executable.empty()) return reflo::cli::ExecSibling(command->executable, argc, argv);

  FLAGS_logtostderr = true;
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      PrintCommandHelp(*command);
      return 0;
    }
    if (arg.rfind("--", 0) != 0 || arg.size() == 2) {
      if (!arg.empty() && arg[0] != '-' &&
          std::find(command->flags.begin(), command->flags.end(), reflo::cli::kPositionalArgs) !=
              command->flags.end()) {
        reflo::cli::PositionalArgs().push_back(arg);
        continue;
      }
      return reflo::cli::UsageError(name, "unexpected argument '" + arg + "' (flags are --name=value)");
    }
    std::string key = arg.substr(2);
    std::string value;
    bool has_value = false;
    const auto eq = key.find('=');
    if (eq != std::string::npos) {
      value = key.substr(eq + 1);
      key = key.substr(0, eq);
      has_value = true;
    }
    gflags::CommandLineFlagInfo info;
    bool known = gflags::GetCommandLineFlagInfo(key.c_str(), &info);
    if (!known && !has_value && key.rfind("no", 0) == 0 &&
        gflags::GetCommandLineFlagInfo(key.substr(2).c_str(), &info) && info.type == "bool") {
      key = key.substr(2);
      value = "false";
      has_value = true;
      known = true;
    }
    const bool allowed = known && (IsLoggingFlag(key) || std::find(command->flags.begin(), command->flags.end(),
                                                                   key) != command->flags.end());
    if (!allowed) {
      return reflo::cli::UsageError(name, "unknown flag --" + key + " (see 'reflo " + name + " --help')");
    }
    if (!has_value) {
      if (info.type == "bool") {
        value = "true";
      } else if (i + 1 < argc) {
        value = argv[++i];
      } else {
        return reflo::cli::UsageError(name, "flag --" + key + " needs a value");
      }
    }
    if (gflags::SetCommandLineOption(key.c_str(), value.c_str()).empty()) {
      return reflo::cli::UsageError(name, "bad value '" + value + "' for --" + key + " (" + info.type + ")");
    }
  }
  google::InitGoogleLogging(argv[0]);
  return command->run();
}
