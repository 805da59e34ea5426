// `reflo simulate`: writes a scenario's scan log, maps, truth, mounts and
// odometry into --out_dir (file names: include/reflo/sim/write_scenario.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include <gflags/gflags.h>

#include "command.h"
#include "common_flags.h"
#include "reflo/sim/scan_simulator.h"
#include "reflo/sim/scenario.h"
#include "reflo/sim/write_scenario.h"

// Also used by `reflo run` (stop after N seconds); defined here once.
DEFINE_double(duration_s, 0.0, "seconds: simulate writes this much driving (0: scenario default); run stops after it (0: until SIGINT)");
DEFINE_string(scenario, "", "simulate: scenario name (reflo simulate --scenario=list prints them)");
DEFINE_int32(position, 0, "simulate: init_N scenarios, static vehicle pose 0..8");
DEFINE_double(speed, 0.0, "simulate: driving speed, m/s (0: the scenario's default)");
DEFINE_double(
    yaw_ramp_s, 0.0,
    "simulate: seconds the yaw rate takes to ramp in or out at a corner (0: the scenario's default)");
DEFINE_double(displacement_mm, -1.0, "simulate: reflector displacement, mm (< 0: the scenario's default)");
DEFINE_int32(max_scans, 0, "simulate: write at most N scans (0: all); run: stop after N scans (0: no limit)");

namespace reflo::cli {
namespace {

std::string NameList() {
  std::string list;
  for (const std::string& n : sim::ScenarioNames()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

int RunSimulate() {
  if (FLAGS_scenario == "list") {
    for (const std::string& n : sim::ScenarioNames()) std::printf("%s\n", n.c_str());
    return 0;
  }
  if (FLAGS_scenario.empty()) return UsageError("simulate", "--scenario is required; known: " + NameList());
  if (FLAGS_out_dir.empty()) return UsageError("simulate", "--out_dir is required");
  if (FLAGS_seed < 0) return UsageError("simulate", "--seed must be >= 0");
  if (FLAGS_max_scans < 0) return UsageError("simulate", "--max_scans must be >= 0");
  sim::ScenarioParams params;
  params.seed = static_cast<uint64_t>(FLAGS_seed);
  params.duration_s = FLAGS_duration_s;
  params.position = FLAGS_position;
  params.speed = FLAGS_speed;
  params.yaw_ramp_s = FLAGS_yaw_ramp_s;
  if (FlagGiven("displacement_mm")) {
    if (!(FLAGS_displacement_mm >= 0.0)) return UsageError("simulate", "--displacement_mm must be >= 0");
    params.displacement = FLAGS_displacement_mm / 1000.0;
  }
  StatusOr<sim::Scenario> scenario = sim::MakeScenario(FLAGS_scenario, params);
  if (!scenario.ok()) return Fail("simulate", scenario.status());
  const auto t0 = std::chrono::steady_clock::now();
  int written = 0;  // fewer than ScanCount() when the scenario's scanner drops revolutions
  const Status st = sim::WriteScenario(*scenario, FLAGS_out_dir, FLAGS_max_scans, &written);
  if (!st.ok()) return Fail("simulate", st);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("simulate: %s seed %d: %d scans, %zu map reflectors -> %s (%.2f s wall, %.0f scans/s)\n",
              scenario->name.c_str(), FLAGS_seed, written, scenario->map.reflectors.size(), FLAGS_out_dir.c_str(),
              seconds, seconds > 0.0 ? written / seconds : 0.0);
  return 0;
}

}  // namespace
}  // namespace reflo::cli

REFLO_COMMAND(simulate, "writes a scan log with ground truth for a named scenario",
              {"scenario", "out_dir", "seed", "duration_s", "position", "speed", "yaw_ramp_s",
               "displacement_mm", "max_scans"},
              reflo::cli::RunSimulate);
