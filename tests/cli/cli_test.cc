// The command line's own contract (interfaces.md section 1): bad usage is
// exit 2 with one line on stderr, help is exit 0.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "../reflo_cli.h"

namespace {

using reflo::testing::CliRun;

CliRun Reflo(const std::string& args) { return reflo::testing::RunReflo(args); }

TEST(Cli, NoCommandIsUsageError) {
  const CliRun run = Reflo("");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("usage: reflo"), std::string::npos);
}

TEST(Cli, UnknownCommandIsUsageError) {
  const CliRun run = Reflo("frobnicate");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("unknown command 'frobnicate'"), std::string::npos);
}

TEST(Cli, HelpListsTheContractsSubcommands) {
  const CliRun run = Reflo("--help");
  EXPECT_EQ(run.exit_code, 0);
  for (const char* name : {"localize", "refine", "simulate", "evaluate", "run", "demo"}) {
    EXPECT_NE(run.output.find(std::string("  ") + name + " "), std::string::npos) << name;
  }
}

TEST(Cli, UnknownFlagIsUsageErrorNamingTheFlag) {
  const CliRun run = Reflo("demo --no_such_flag=1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("unknown flag --no_such_flag"), std::string::npos) << run.output;
}

TEST(Cli, FlagOfAnotherSubcommandIsRefused) {
  // --map_out belongs to refine, not to demo.
  const CliRun run = Reflo("demo --map_out=x.yaml");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("unknown flag --map_out"), std::string::npos) << run.output;
}

TEST(Cli, BadFlagValueIsUsageError) {
  const CliRun run = Reflo("demo --seed=notanumber");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.output.find("bad value 'notanumber' for --seed"), std::string::npos) << run.output;
}

TEST(Cli, SubcommandHelpListsItsFlags) {
  const CliRun run = Reflo("demo --help");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_NE(run.output.find("--out_dir"), std::string::npos) << run.output;
}

}  // namespace

namespace {

// Mean error (mm) of the demo's table row that starts with `label`.
double DemoMean(const std::string& output, const std::string& label) {
  const auto pos = output.find("| " + label);
  if (pos == std::string::npos) return -1.0;
  const auto bar = output.find('|', pos + 2);
  return std::strtod(output.c_str() + bar + 1, nullptr);
}

TEST(Cli, DemoRunsEndToEndAndRefinementHelps) {
  char tmpl[] = "/tmp/reflo-cli-demo-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const CliRun run = Reflo(std::string("demo --out_dir=") + tmpl + "/out");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const double nominal = DemoMean(run.output, "nominal map and mount");
  const double refined = DemoMean(run.output, "refined map and mount");
  ASSERT_GT(nominal, 0.0) << run.output;
  ASSERT_GT(refined, 0.0) << run.output;
  // Measured (seed 1): 9.88 mm with the nominal map (30 mm displaced reflectors,
  // 1.5 deg mount yaw error), 1.94 mm refined. Require at least a 3x gain.
  EXPECT_LT(refined * 3.0, nominal) << run.output;
  std::system((std::string("rm -rf ") + tmpl).c_str());
}

}  // namespace
