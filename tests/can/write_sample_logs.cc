// Writes candump logs of every reflo CAN frame with known values, and CSVs
// of those values, for the Python DBC checks (check_dbc.py):
//   OUT_DIR/ext.log, ext_expected.csv        SORLA + all extension frames
//   OUT_DIR/inputs.log, inputs_expected.csv  the input frames
//   OUT_DIR/reasons.csv                      every FailReason: code,word (the DBC's VAL_ table)
// Usage: can_write_sample_logs OUT_DIR
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "reflo/can/can_output.h"
#include "reflo/can/candump.h"
#include "reflo/can/input_frames.h"
#include "reflo/core/fail_reason.h"
#include "reflo/core/pose2.h"

namespace {

using reflo::DegToRad;
using reflo::FailReason;
using reflo::kAllFailReasons;
using reflo::kNumFailReasons;
using reflo::LocalizationResult;
using reflo::NavStatus;
using reflo::Pose2;
using reflo::RadToDeg;
namespace can = reflo::can;

int WriteExtensions(const std::string& dir) {
  can::CanOutputOptions o;
  o.candump_path = dir + "/ext.log";
  o.extensions.quality.enabled = o.extensions.velocity.enabled = true;
  o.extensions.covariance.enabled = o.extensions.timestamp.enabled = true;
  auto out = can::CanOutput::Create(o);
  if (!out.ok()) return std::fprintf(stderr, "%s\n", out.status().message().c_str()), 1;
  std::FILE* csv = std::fopen((dir + "/ext_expected.csv").c_str(), "w");
  if (csv == nullptr) return 1;
  std::fprintf(csv,
               "stamp,status,x,y,theta_deg,rms,matched,detected,vx,vy,omega,has_cov,sigma_x,sigma_y,rho,"
               "sigma_theta_deg,counter,predicted,reason\n");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const NavStatus statuses[] = {NavStatus::kNotLocalized, NavStatus::kExcellent, NavStatus::kGood,
                                NavStatus::kNormal,       NavStatus::kMismatch,  NavStatus::kFailure};
  int unlocalized = 0;
  for (int k = 0; k < 36; ++k) {
    LocalizationResult r;
    r.stamp = 1700000000.0 + 0.05 * k + 0.0000004 * k;
    r.status = statuses[k % 6];
    // Status 0/4/5 (18 cycles) take every reason code 1..11 in turn; status 1-3 none.
    if (!reflo::IsLocalized(r.status)) r.reason = kAllFailReasons[1 + unlocalized++ % (kNumFailReasons - 1)];
    // Large and negative values, headings across +-180 deg.
    r.T_map_vehicle =
        Pose2(2000.0 * u(rng), 300.0 * u(rng), DegToRad(179.0 + 3.0 * u(rng)) * (k % 2 ? 1 : -1));
    r.rms = 0.5 * (u(rng) + 1.0);
    r.matched = k * 7 % 40;
    r.detected = r.matched + k % 5;
    r.velocity = Eigen::Vector3d(3.0 * u(rng), 0.5 * u(rng), 1.5 * u(rng));
    r.has_covariance = k % 3 != 0;
    const double sx = 0.004 * (u(rng) + 1.1), sy = 0.003 * (u(rng) + 1.1), st = 0.01 * (u(rng) + 1.1);
    const double rho = 0.9 * u(rng);
    r.covariance << sx * sx, rho * sx * sy, 0, rho * sx * sy, sy * sy, 0, 0, 0, st * st;
    (*out)->Publish(r);
    const bool posed = r.status != NavStatus::kNotLocalized;
    std::fprintf(csv, "%.6f,%d,%.6f,%.6f,%.6f,%.6f,%d,%d,%.6f,%.6f,%.6f,%d,%.7f,%.7f,%.6f,%.6f,%d,%d,%d\n",
                 r.stamp, static_cast<int>(r.status), posed ? r.T_map_vehicle.x : 0.0,
                 posed ? r.T_map_vehicle.y : 0.0, posed ? RadToDeg(r.T_map_vehicle.theta) : 0.0, r.rms,
                 r.matched, r.detected, r.velocity.x(), r.velocity.y(), r.velocity.z(),
                 r.has_covariance ? 1 : 0, sx, sy, rho, RadToDeg(st), k % 256,
                 (r.status == NavStatus::kMismatch || r.status == NavStatus::kFailure) ? 1 : 0,
                 reflo::FailReasonCode(r.reason));
  }
  std::fclose(csv);
  const reflo::Status s = (*out)->Close();
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  return 0;
}

int WriteReasons(const std::string& dir) {
  std::FILE* csv = std::fopen((dir + "/reasons.csv").c_str(), "w");
  if (csv == nullptr) return 1;
  std::fprintf(csv, "code,word\n");
  for (FailReason r : kAllFailReasons)
    std::fprintf(csv, "%d,%s\n", reflo::FailReasonCode(r), reflo::ToString(r));
  return std::fclose(csv) == 0 ? 0 : 1;
}

int WriteInputs(const std::string& dir) {
  can::CandumpSinkOptions o;
  o.path = dir + "/inputs.log";
  auto sink = can::CandumpSink::Open(o);
  if (!sink.ok()) return std::fprintf(stderr, "%s\n", sink.status().message().c_str()), 1;
  std::FILE* csv = std::fopen((dir + "/inputs_expected.csv").c_str(), "w");
  if (csv == nullptr) return 1;
  std::fprintf(csv, "stamp,id,x,y,theta_deg,command,v,omega\n");
  const can::InputFrameOptions ids;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  bool clamped = false;
  for (int k = 0; k < 12; ++k) {
    const double stamp = 100.0 + 0.1 * k;
    const Pose2 pose(8000.0 * u(rng), 8000.0 * u(rng), DegToRad(180.0 * u(rng)));
    (*sink)->Send(can::EncodeSetPoseFrame(ids.set_pose_id, pose, &clamped), stamp);
    std::fprintf(csv, "%.6f,%u,%.6f,%.6f,%.6f,0,0,0\n", stamp, ids.set_pose_id, pose.x, pose.y,
                 RadToDeg(pose.theta));
    (*sink)->Send(can::EncodeCommandFrame(ids.command_id, can::kCommandReinitialize), stamp);
    std::fprintf(csv, "%.6f,%u,0,0,0,1,0,0\n", stamp, ids.command_id);
    const double v = 9.0 * u(rng), omega = 9.0 * u(rng);
    (*sink)->Send(can::EncodeOdometryFrame(ids.odometry_id, v, omega, &clamped), stamp);
    std::fprintf(csv, "%.6f,%u,0,0,0,0,%.7f,%.7f\n", stamp, ids.odometry_id, v, omega);
  }
  std::fclose(csv);
  const reflo::Status s = (*sink)->Close();
  if (!s.ok()) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  return clamped ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  if (WriteExtensions(argv[1]) != 0) return 1;
  if (WriteReasons(argv[1]) != 0) return 1;
  return WriteInputs(argv[1]);
}
