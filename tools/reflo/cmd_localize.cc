// reflo localize: offline replay, scan log + map(s) -> pose CSV (interfaces.md section 1).
//
// Pose CSV columns: stamp,x,y,theta,status,rms,matched (section 6), then the
// extra columns
//   detected  reflectors extracted from the scan
//   vx,vy     m/s, vehicle-frame velocity of the motion model
//   omega     rad/s, yaw rate of the motion model
//   cov_xx, cov_yy, cov_tt  variances of x (m^2), y (m^2), theta (rad^2) of
//             T_map_vehicle from the Gauss-Newton step (0 when there is none)
// and last `reason` (section 9: why a status 0/4/5 scan is not localized).
// The summary line ends with the count of each reason (reason_counts.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "command.h"
#include "common_flags.h"
#include "localization_inputs.h"
#include "scan_input.h"
#include "reason_counts.h"
#include "reflo/can/can_output.h"
#include "reflo/core/localizer.h"
#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/io/odometry_csv.h"
#include "reflo/io/pose_csv.h"
#include "reflo/io/prefetch_scan_reader.h"
#include "reflo/io/scan_log.h"

DEFINE_bool(print_config, false, "localize: print the effective options (every --config section) as YAML and exit");

namespace reflo::cli {
namespace {

constexpr const char* kName = "localize";


int RunLocalize() {
  LocalizationInputs inputs;
  if (Status s = LoadConfigFlag(&inputs.config); !s.ok()) return Fail(kName, s);
  if (FLAGS_print_config) {
    std::fputs(DumpConfig(inputs.config).c_str(), stdout);
    return 0;
  }
  if (FLAGS_map.empty()) return UsageError(kName, "--map=FILE is required");
  if (FLAGS_scans.empty()) return UsageError(kName, "--scans=FILE is required");
  if (FLAGS_poses_out.empty()) return UsageError(kName, "--poses_out=FILE is required");
  if (!(FLAGS_scan_rate_hz > 0.0) || !std::isfinite(FLAGS_scan_rate_hz)) {
    return UsageError(kName, "--scan_rate_hz must be a positive number");
  }
  StatusOr<ScanFormat> format = ParseScanFormat(FLAGS_format);
  if (!format.ok()) return UsageError(kName, "--format: " + format.status().message());
  Pose2 initial_pose;
  const bool has_initial_pose = !FLAGS_initial_pose.empty();
  if (has_initial_pose && !ParsePose(FLAGS_initial_pose, &initial_pose)) {
    return UsageError(kName, "--initial_pose must be x,y,theta (three numbers, m, m, rad), got '" +
                                 FLAGS_initial_pose + "'");
  }

  if (Status s = LoadMapsAndMount(&inputs); !s.ok()) return Fail(kName, s);
  std::vector<OdomSample> odometry;
  if (!FLAGS_odom.empty()) {
    std::string warning;
    StatusOr<std::vector<OdomSample>> o = ReadOdometryInput(FLAGS_odom, &warning);
    if (!o.ok()) return Fail(kName, o.status());
    if (!warning.empty()) std::fprintf(stderr, "reflo %s: warning: %s\n", kName, warning.c_str());
    odometry = std::move(*o);
  }
  ScanReaderOptions reader_options;
  reader_options.format = *format;
  reader_options.scan_rate_hz = FLAGS_scan_rate_hz;
  StatusOr<std::unique_ptr<ScanReader>> opened = OpenScanInput(FLAGS_scans, reader_options);
  if (!opened.ok()) return Fail(kName, opened.status());
  // Parsing the log overlaps with localizing: the replay goes at the slower one's pace.
  StatusOr<std::unique_ptr<ScanReader>> reader =
      std::unique_ptr<ScanReader>(std::make_unique<PrefetchScanReader>(std::move(*opened)));

  StatusOr<std::unique_ptr<Localizer>> localizer =
      Localizer::Create(inputs.config.localizer, inputs.map, inputs.init_map.get(), inputs.mount.T_vehicle_lidar);
  if (!localizer.ok()) return Fail(kName, localizer.status());

  const std::vector<std::string> extra = {"detected", "vx", "vy", "omega", "cov_xx", "cov_yy", "cov_tt"};
  StatusOr<std::unique_ptr<PoseCsvWriter>> writer = PoseCsvWriter::Open(FLAGS_poses_out, extra);
  if (!writer.ok()) return Fail(kName, writer.status());

  // CAN output setup hook (--can_log / --can_iface): create the CanOutput here.
  std::unique_ptr<can::CanOutput> can_output;
  if (!FLAGS_can_log.empty() || !FLAGS_can_iface.empty()) {
    can::CanOutputOptions can_options = inputs.config.can;  // frame options from --config
    can_options.input.enabled = false;  // a replay has no vehicle to listen to (only `run` reads input frames)
    can_options.candump_path = FLAGS_can_log;
    can_options.socketcan_iface = FLAGS_can_iface;
    can_options.sorla.scan_rate_hz = FLAGS_scan_rate_hz;  // settings byte of 0x260
    StatusOr<std::unique_ptr<can::CanOutput>> created = can::CanOutput::Create(can_options);
    if (!created.ok()) return Fail(kName, created.status());
    can_output = std::move(created).value();
  }

  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();  // CPU time too: on a loaded machine wall time says little
  Scan scan;
  PoseRecord record;
  record.extra.resize(extra.size());
  for (size_t i = 0; i < extra.size(); ++i) record.extra[i].first = extra[i];
  size_t next_odom = 0;
  long scans = 0, localized = 0;
  ReasonCounts reasons{};
  bool first = true;
  // Where the replay's time goes (printed in the summary): waiting for the reader thread (the
  // part of reading that the localizing does not hide), localizing, writing. CPU time counts both threads.
  using Clock = std::chrono::steady_clock;
  Clock::duration t_read{}, t_localize{}, t_write{};
  while (true) {
    const auto ta = Clock::now();
    Status s = (*reader)->Next(&scan);
    const auto tb = Clock::now();
    t_read += tb - ta;
    if (s.code() == StatusCode::kEndOfData) break;
    if (!s.ok()) return Fail(kName, s);  // the writer's temporary file is removed: no partial output
    // Odometry known by the end of this scan, as it would be live.
    while (next_odom < odometry.size() && odometry[next_odom].stamp <= scan.EndTime()) {
      (*localizer)->AddOdometry(odometry[next_odom++]);
    }
    if (first && has_initial_pose) (*localizer)->SetPose(initial_pose, scan.stamp);
    first = false;
    const LocalizationResult& r = (*localizer)->Process(scan);
    const auto tc = Clock::now();
    t_localize += tc - tb;
    // CAN output hook: publish `r` here.
    if (can_output) can_output->Publish(r);
    record.stamp = r.stamp;
    record.T_map_vehicle = r.T_map_vehicle;
    record.status = r.status;
    record.rms = r.rms;
    record.matched = r.matched;
    record.reason = r.reason;
    record.extra[0].second = r.detected;
    record.extra[1].second = r.velocity.x();
    record.extra[2].second = r.velocity.y();
    record.extra[3].second = r.velocity.z();
    record.extra[4].second = r.has_covariance ? r.covariance(0, 0) : 0.0;
    record.extra[5].second = r.has_covariance ? r.covariance(1, 1) : 0.0;
    record.extra[6].second = r.has_covariance ? r.covariance(2, 2) : 0.0;
    s = (*writer)->Write(record);
    if (!s.ok()) return Fail(kName, s);
    t_write += Clock::now() - tc;
    ++scans;
    if (IsLocalized(r.status)) ++localized;
    ++reasons[FailReasonCode(r.reason)];  // in range: the writer refused any other
  }
  if (const std::string w = (*reader)->warning(); !w.empty()) {
    std::fprintf(stderr, "reflo %s: warning: %s\n", kName, w.c_str());
  }
  if (can_output) {
    // Before the pose CSV: a failed CAN log then leaves no output at all.
    const Status can_status = can_output->Close();
    std::fprintf(stderr, "reflo localize: %s\n", can_output->Summary().c_str());
    if (!can_status.ok()) return Fail(kName, can_status);
  }
  Status s = (*writer)->Close();
  if (!s.ok()) return Fail(kName, s);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  const auto us_per_scan = [scans](Clock::duration d) {
    return scans > 0 ? std::chrono::duration<double, std::micro>(d).count() / scans : 0.0;
  };
  std::fprintf(stderr,
               "reflo localize: %ld scans, %.1f %% localized (status 1-3), %.0f scans/s replay, %.0f per CPU second "
               "(per scan: waiting for the reader %.1f us, localize %.1f us, CAN + pose CSV %.1f us); %s\n",
               scans, scans > 0 ? 100.0 * localized / scans : 0.0, seconds > 0 ? scans / seconds : 0.0,
               cpu_seconds > 0 ? scans / cpu_seconds : 0.0, us_per_scan(t_read), us_per_scan(t_localize), us_per_scan(t_write), ReasonCountsText(reasons).c_str());
  return 0;
}

}  // namespace

// Registered directly: the flag list's commas would split the REFLO_COMMAND macro's arguments.
static CommandRegistrar localize_registrar(
    "localize", "offline replay: scan log + map(s) -> pose CSV (+ CAN log)",
    {"map", "scans", "poses_out", "init_map", "mount", "config", "can_log", "can_iface", "initial_pose", "odom",
     "format", "scan_rate_hz", "print_config", "scan_topic", "odom_topic"},
    RunLocalize);

}  // namespace reflo::cli
