#include "reflo/sim/write_scenario.h"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>

#include "reflo/io/atomic_file.h"
#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/io/odometry_csv.h"
#include "reflo/io/pose_csv.h"
#include "reflo/io/scan_log.h"
#include "reflo/sim/scan_simulator.h"

namespace reflo::sim {
namespace {

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string PoseYaml(const Pose2& p) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "{x: %.6f, y: %.6f, yaw: %.9f}", p.x, p.y, p.theta);
  return buf;
}

std::string ScenarioYaml(const Scenario& s, int scans, double last_stamp) {
  char buf[512];
  std::string y = "# reflo-scenario 1\n";
  y += "name: " + s.name + "\n";
  y += "seed: " + std::to_string(s.seed) + "\n";
  y += "description: " + Quote(s.description) + "\n";
  std::snprintf(buf, sizeof(buf), "start_stamp: %.6f\nlast_stamp: %.6f\nscans: %d\n", s.start_stamp, last_stamp,
                scans);
  y += buf;
  const ScannerModel& m = s.scanner;
  std::snprintf(buf, sizeof(buf),
                "scanner: {beams: %d, rate_hz: %g, counter_clockwise: %s, max_range: %g, min_range: %g, "
                "range_sigma: %g, mixed_pixels: %s}\n",
                m.beams, m.rate_hz, m.rotation == Rotation::kCounterClockwise ? "true" : "false", m.max_range,
                m.min_range, m.range_sigma, m.mixed_pixels == MixedPixels::kOn ? "true" : "false");
  y += buf;
  // The harder scanner's fields, only when used (older scenarios' files stay as they were).
  if (m.mixed_pixel_footprint_beams > 0.0 || m.drop_probability > 0.0 || m.rate_error != 0.0) {
    std::snprintf(buf, sizeof(buf),
                  "scanner_realism: {mixed_pixel_footprint_beams: %g, mixed_pixel_halo_energy: %g, "
                  "drop_probability: %g, drop_burst_probability: %g, drop_burst_max: %d, rate_error: %g}\n",
                  m.mixed_pixel_footprint_beams, m.mixed_pixel_halo_energy, m.drop_probability,
                  m.drop_burst_probability, m.drop_burst_max, m.rate_error);
    y += buf;
  }
  y += "true_mount: " + PoseYaml(s.true_mount.T_vehicle_lidar) + "\n";
  y += "nominal_mount: " + PoseYaml(s.nominal_mount.T_vehicle_lidar) + "\n";
  const OdometryNoise& o = s.odometry;
  std::snprintf(buf, sizeof(buf),
                "odometry: {rate_hz: %g, v_sigma: %g, omega_sigma: %g, v_scale_error: %g, omega_scale_error: %g, "
                "omega_bias: %g}\n",
                o.rate_hz, o.v_sigma, o.omega_sigma, o.v_scale_error, o.omega_scale_error, o.omega_bias);
  y += buf;
  std::snprintf(buf, sizeof(buf), "world: {reflectors: %zu, walls: %zu, pillars: %zu, spurious: %zu}\n",
                s.world.reflectors.size(), s.world.walls.size(), s.world.pillars.size(), s.world.spurious.size());
  y += buf;
  y += "parameters:\n";
  for (const auto& kv : s.parameters) y += "  " + kv.first + ": " + kv.second + "\n";
  return y;
}

Status InDir(const Status& st, const std::string& file) {
  if (st.ok()) return st;
  return Status(st.code(), file + ": " + st.message());
}

}  // namespace

Status WriteScenario(const Scenario& scenario, const std::string& dir, int max_scans, int* scans_written) {
  if (!scenario.trajectory) return Status::Internal("scenario " + scenario.name + " has no trajectory");
  if (dir.empty()) return Status::InvalidInput("output folder is empty");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return Status::IoError(dir + ": cannot create folder" + (ec ? ": " + ec.message() : ""));
  }
  const std::string base = dir + "/";

  Status st = WriteMap(base + "map.yaml", scenario.map);
  if (!st.ok()) return InDir(st, base + "map.yaml");
  if (scenario.init_map) {
    st = WriteMap(base + "init_map.yaml", *scenario.init_map);
    if (!st.ok()) return InDir(st, base + "init_map.yaml");
  }
  st = WriteMap(base + "true_map.yaml", TrueMap(scenario.world, scenario.map));
  if (!st.ok()) return InDir(st, base + "true_map.yaml");
  st = WriteMount(base + "mount.yaml", scenario.nominal_mount, {"nominal mount handed to the localizer"});
  if (!st.ok()) return st;
  st = WriteMount(base + "true_mount.yaml", scenario.true_mount, {"true mount used by the simulation"});
  if (!st.ok()) return st;

  auto scans = ScanWriter::Open(base + "scans.log");
  if (!scans.ok()) return scans.status();
  // Truth is always "localized": no reason column (the reader accepts files without it).
  auto truth = PoseCsvWriter::Open(base + "truth.csv", {}, PoseCsvWriter::ReasonColumn::kOmit);
  if (!truth.ok()) return truth.status();
  ScanSimulator sim(scenario, scenario.seed);
  Scan scan;
  PoseRecord record;
  int written = 0;
  double last_stamp = scenario.start_stamp;
  while ((max_scans <= 0 || written < max_scans) && sim.Next(&scan, &record)) {
    st = (*scans)->Write(scan);
    if (!st.ok()) return st;
    st = (*truth)->Write(record);
    if (!st.ok()) return st;
    last_stamp = record.stamp;
    ++written;
  }
  std::vector<OdomSample> odom = SimulateOdometry(scenario, 0.0, scenario.seed);
  const double rate = scenario.odometry.rate_hz;
  while (!odom.empty() && odom.back().stamp > last_stamp + 1.0 / rate + 1e-9) odom.pop_back();
  st = WriteOdometry(base + "odom.csv", odom);
  if (!st.ok()) return st;
  st = (*scans)->Close();
  if (!st.ok()) return st;
  st = (*truth)->Close();
  if (!st.ok()) return st;
  if (scans_written != nullptr) *scans_written = written;
  return WriteFileAtomically(base + "scenario.yaml", ScenarioYaml(scenario, written, last_stamp));
}

}  // namespace reflo::sim
