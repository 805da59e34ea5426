// reflo survey: a reflector map from logged drives, no map needed
// (interfaces.md section 9; issue 11 section 2). Built into reflo-refine
// with `reflo refine`: it solves the refinement's Ceres problem.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gflags/gflags.h>

#include "command.h"
#include "common_flags.h"
#include "localization_inputs.h"
#include "reflo/io/atomic_file.h"
#include "reflo/io/map_io.h"
#include "reflo/io/mount_io.h"
#include "reflo/io/odometry_csv.h"
#include "reflo/io/scan_log.h"
#include "reflo/survey/survey.h"
#include "reflo/survey/survey_check.h"
#include "reflo/survey/survey_report.h"

DEFINE_string(anchors, "", "survey: map file of 2+ surveyed reflectors that fix the map frame");
DEFINE_string(drawing, "", "survey: map file whose ids the surveyed reflectors take");
DEFINE_string(truth_map, "", "survey: true reflector map (simulation): prints the surveyed map's errors against it");

namespace reflo::cli {
namespace {

constexpr const char* kName = "survey";

void Progress(const std::string& line) {
  static const auto start = std::chrono::steady_clock::now();
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "reflo survey: [%6.1f s] %s\n", t, line.c_str());
}

class FileScanSource : public survey::ScanSource {
 public:
  FileScanSource(std::vector<std::string> files, ScanReaderOptions options)
      : files_(std::move(files)), options_(options) {}
  int num_logs() const override { return static_cast<int>(files_.size()); }
  std::string label(int log) const override { return files_[log]; }
  Status Read(int log, const std::function<void(const Scan&)>& fn) const override {
    auto reader = ScanReader::Open(files_[log], options_);
    if (!reader.ok()) return reader.status();
    Scan scan;
    long n = 0;
    while (true) {
      Status s = (*reader)->Next(&scan);
      if (s.code() == StatusCode::kEndOfData) break;
      if (!s.ok()) return s;
      fn(scan);
      ++n;
    }
    if (n == 0) return Status::InvalidInput(files_[log] + ": the scan log contains no scans");
    return Status::Ok();
  }

 private:
  std::vector<std::string> files_;
  ScanReaderOptions options_;
};

std::string SigmaComment(const survey::SurveyedReflector& r, bool relative) {
  char buf[160];
  if (!r.has_sigma) {
    std::snprintf(buf, sizeof(buf), "sigma unknown; %s; %d observations", refine::ToString(r.state), r.observations);
    return buf;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(r.covariance);
  std::snprintf(buf, sizeof(buf), "1-sigma x %.2f mm, y %.2f mm (major %.2f mm)%s%s%s",
                1000.0 * std::sqrt(std::max(r.covariance(0, 0), 0.0)),
                1000.0 * std::sqrt(std::max(r.covariance(1, 1), 0.0)),
                1000.0 * std::sqrt(std::max(es.eigenvalues()(1), 0.0)), relative ? " relative" : "",
                r.anchor ? "; anchor (held)" : "",
                r.state == refine::ReflectorState::kWeak ? "; weak: front-end position" : "");
  return buf;
}

int RunSurvey() {
  const auto t0 = std::chrono::steady_clock::now();
  Progress("start");
  if (FLAGS_scans.empty()) return UsageError(kName, "--scans=FILE[,FILE...] is required");
  if (FLAGS_map_out.empty()) return UsageError(kName, "--map_out=FILE is required");
  if (!(FLAGS_scan_rate_hz > 0.0) || !std::isfinite(FLAGS_scan_rate_hz)) {
    return UsageError(kName, "--scan_rate_hz must be a positive number");
  }
  const std::vector<std::string> scans = SplitList(FLAGS_scans);
  for (const auto& s : scans) {
    if (s.empty()) return UsageError(kName, "--scans has an empty file name");
  }
  survey::SurveyInputs in;
  if (!FLAGS_odom.empty()) {
    const std::vector<std::string> odom = SplitList(FLAGS_odom);
    if (odom.size() != scans.size()) {
      return UsageError(kName, "--odom needs one file per scan log (" + std::to_string(scans.size()) + "), got " +
                                   std::to_string(odom.size()));
    }
    for (const auto& f : odom) {
      auto o = ReadOdometry(f);
      if (!o.ok()) return Fail(kName, o.status());
      in.odometry.push_back(std::move(*o));
    }
  }
  if (!FLAGS_initial_pose.empty()) {
    Pose2 p;
    if (!ParsePose(FLAGS_initial_pose, &p)) {
      return UsageError(kName, "--initial_pose must be x,y,theta (three numbers, m, m, rad), got '" +
                                   FLAGS_initial_pose + "'");
    }
    in.initial_pose = p;
  }
  StatusOr<ScanFormat> format = ParseScanFormat(FLAGS_format);
  if (!format.ok()) return UsageError(kName, "--format: " + format.status().message());
  ScanReaderOptions reader;
  reader.format = *format;
  reader.scan_rate_hz = FLAGS_scan_rate_hz;
  Config config;
  if (Status st = LoadConfigFlag(&config); !st.ok()) return Fail(kName, st);
  if (!FLAGS_mount.empty()) {
    auto m = ReadMount(FLAGS_mount);
    if (!m.ok()) return Fail(kName, m.status());
    in.mount = *m;
  }
  if (!FLAGS_anchors.empty()) {
    auto m = ReadMap(FLAGS_anchors, /*min_reflectors=*/2);
    if (!m.ok()) return Fail(kName, m.status());
    in.anchors = std::move(*m);
  }
  if (!FLAGS_drawing.empty()) {
    auto m = ReadMap(FLAGS_drawing);
    if (!m.ok()) return Fail(kName, m.status());
    in.drawing = std::move(*m);
  }
  in.localizer = config.localizer;
  in.keyframes = config.refine_keyframes;
  in.refine = config.refine;
  // No flag sets a survey option: the config's `survey:` section (or its defaults) alone.
  in.survey = config.survey;
  FileScanSource source(scans, reader);
  in.scans = &source;

  auto result = survey::RunSurvey(in, Progress);
  if (!result.ok()) return Fail(kName, result.status());
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  MapComments comments;
  comments.header.push_back("written by reflo survey from " + FLAGS_scans);
  comments.header.push_back(result->frame_note);
  comments.header.push_back(result->sigma_relative
                                ? "1-sigma relative to the rest of the map (the frame is not surveyed)"
                                : "1-sigma in the anchors' frame");
  for (const auto& r : result->reflectors) comments.reflectors.push_back(SigmaComment(r, result->sigma_relative));
  if (!FLAGS_report.empty()) {
    survey::SurveyReportInputs report;
    report.result = &*result;
    report.input_files = scans;
    report.mount_estimated = !FLAGS_mount_out.empty();
    report.elapsed_s = elapsed;
    Status s = WriteFileAtomically(FLAGS_report, survey::RenderSurveyReport(report));
    if (!s.ok()) return Fail(kName, s);
  }
  Status s = WriteMap(FLAGS_map_out, result->map, comments);
  if (!s.ok()) return Fail(kName, s);
  if (!FLAGS_mount_out.empty()) {
    std::vector<std::string> mount_comments = {"written by reflo survey from " + FLAGS_scans};
    const char* names[3] = {"x", "y", "yaw"};
    for (int c = 0; c < 3; ++c) {
      if (result->refined.mount_state[c] != refine::MountComponentState::kEstimated) {
        mount_comments.push_back(std::string(names[c]) + " held at its prior: " + result->refined.mount_reason[c]);
      }
    }
    s = WriteMount(FLAGS_mount_out, result->refined.mount, mount_comments);
    if (!s.ok()) return Fail(kName, s);
  }

  std::printf("%s\n", result->frame_note.c_str());
  std::printf("map: %zu reflectors -> %s; %zu rejected candidates, %zu loop closures; residual RMS %.2f mm\n",
              result->map.reflectors.size(), FLAGS_map_out.c_str(), result->rejected.size(),
              result->closures.size(), result->refined.rms_after * 1000.0);
  int transients = 0;
  for (const auto& r : result->rejected) {
    if (r.reason != survey::RejectReason::kMoving && r.reason != survey::RejectReason::kVanished) continue;
    ++transients;
    std::printf("transient: %s at (%.2f, %.2f) m, %d sightings, %.1f-%.1f s\n", survey::ToString(r.reason),
                r.position.x(), r.position.y(), r.sightings, r.first_seen, r.last_seen);
  }
  std::printf("transients rejected: %d\n", transients);
  if (FLAGS_drawing.size()) {
    std::printf("drawing: %zu reflectors not found:", result->drawing_not_found.size());
    for (int id : result->drawing_not_found) std::printf(" %d", id);
    std::printf("; %zu found but not on the drawing (new ids):", result->not_on_drawing.size());
    for (int id : result->not_on_drawing) std::printf(" %d", id);
    std::printf("\n");
  }
  for (size_t l = 0; l < result->odometry_scale.size(); ++l) {
    if (std::isfinite(result->odometry_scale[l])) {
      std::printf("odometry scale (log %zu): %.5f\n", l, result->odometry_scale[l]);
    }
  }
  const Pose2& m = result->refined.mount.T_vehicle_lidar;
  std::printf("mount: x %.4f m (%s), y %.4f m (%s), yaw %.4f deg (%s)%s\n", m.x,
              refine::ToString(result->refined.mount_state[0]), m.y, refine::ToString(result->refined.mount_state[1]),
              RadToDeg(m.theta), refine::ToString(result->refined.mount_state[2]),
              FLAGS_mount_out.empty() ? " (not written: no --mount_out)" : "");
  for (const auto& w : result->warnings) std::printf("warning: %s\n", w.c_str());
  if (!FLAGS_truth_map.empty()) {
    auto truth = ReadMap(FLAGS_truth_map);
    if (!truth.ok()) return Fail(kName, truth.status());
    const survey::SurveyCheck c = survey::CheckSurvey(*result, *truth, 0.15, in.survey.slam.min_baseline);
    if (!c.aligned) {
      std::printf("truth: the surveyed map does not match %s\n", FLAGS_truth_map.c_str());
    } else {
      std::printf("truth: %d true reflectors, %d seen from 2+ places, %d of them in the map exactly once, %d missing, "
                  "%d duplicated, %d surveyed reflectors not real\n",
                  c.true_reflectors, c.seen_two_places, c.found_once, c.missing, c.duplicated, c.extra);
      std::printf("truth: map error RMS %.3f mm after the best rigid alignment (max %.3f mm), %.3f mm as surveyed\n",
                  c.rms_aligned * 1000.0, c.max_aligned * 1000.0, c.rms_raw * 1000.0);
      if (c.ids_checked > 0) std::printf("truth: %d ids checked, %d wrong\n", c.ids_checked, c.ids_wrong);
    }
  }
  PrintTimeAndMemory(elapsed);
  return 0;
}

}  // namespace

// Registered directly: the flag list's commas would split the REFLO_COMMAND macro's arguments.
static CommandRegistrar survey_registrar(
    "survey", "logged drives -> reflector map, no map needed (Ceres)",
    {"scans", "odom", "mount", "mount_out", "anchors", "drawing", "config", "report", "map_out", "initial_pose",
     "format", "scan_rate_hz", "truth_map"},
    RunSurvey);

}  // namespace reflo::cli
