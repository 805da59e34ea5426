// Larger layouts: the warehouse (hundreds of reflectors), the mounting
// calibration drives and the refinement timing site.
#include <cmath>
#include <string>

#include "scenario_util.h"
#include "scenarios.h"

namespace reflo::sim::internal {
namespace {

// Layout irregularities come from a fixed stream so that a building is the
// same for every seed; the seed drives noise, survey errors and displacements.
constexpr uint64_t kLayoutSeed = 0x5EEDF00Dull;
constexpr double kMountGap = 0.045;  // m, reflector centre to its wall (radius + 5 mm bracket)

// A rectangular lap of straights a (along the heading) and b (across),
// turning by +-90 deg at each corner.
void Lap(TrajectoryBuilder* t, double a, double b, double turn_sign, double omega) {
  for (int k = 0; k < 2; ++k) {
    t->StraightDistance(a);
    t->Turn(turn_sign * kPi / 2.0, omega);
    t->StraightDistance(b);
    t->Turn(turn_sign * kPi / 2.0, omega);
  }
}

// The warehouse hall: 60 m x 40 m, 8 pallet racks (48 m x 1.2 m) along x with
// 3.5 m aisles, reflectors on the rack uprights and the walls.
void AddWarehouseHall(SceneBuilder* sb) {
  Rng layout(kLayoutSeed);
  sb->AddPolygon({0.0, 0.0, 60.0, 0.0, 60.0, 40.0, 0.0, 40.0}, 0.5);
  int id = 1;
  for (int k = 0; k < 8; ++k) {
    const double yc = 3.5 + 4.7 * k;
    sb->AddBox(6.0, yc - 0.6, 54.0, yc + 0.6, 0.35 + 0.05 * (k % 3));
    for (int face = -1; face <= 1; face += 2) {
      for (int j = 0; j < 12; ++j) {
        const double x = 6.5 + 4.0 * j + layout.Uniform(-0.15, 0.15);
        if (layout.Uniform() < 0.08) continue;  // an upright without a reflector
        sb->AddReflector(id++, x, yc + face * (0.6 + kMountGap));
      }
    }
  }
  for (int j = 0; j < 10; ++j) {
    sb->AddReflector(id++, 3.0 + 6.0 * j + layout.Uniform(-0.2, 0.2), kMountGap);
    sb->AddReflector(id++, 3.0 + 6.0 * j + layout.Uniform(-0.2, 0.2), 40.0 - kMountGap);
  }
  for (int j = 0; j < 6; ++j) {
    sb->AddReflector(id++, kMountGap, 4.0 + 6.0 * j + layout.Uniform(-0.2, 0.2));
    sb->AddReflector(id++, 60.0 - kMountGap, 4.0 + 6.0 * j + layout.Uniform(-0.2, 0.2));
  }
}

// Where the warehouse drives start: the west end of aisle 0, heading east.
const Eigen::Vector2d kWarehouseStart(5.0, 5.85);

// The hall, the speed (params' or 1.5 m/s) and the initialization map around
// the start; returns the speed.
double SetUpWarehouse(const ScenarioParams& params, Scenario* s, SceneBuilder* sb) {
  const double speed = params.speed > 0.0 ? params.speed : 1.5;
  sb->Param("speed", speed);
  AddWarehouseHall(sb);
  FlagInitNear(s, kWarehouseStart, 9.0);
  return speed;
}

}  // namespace

StatusOr<Scenario> MakeWarehouse(const ScenarioParams& params) {
  Scenario s = BaseScenario("warehouse", params);
  SceneBuilder sb(&s);
  const double speed = SetUpWarehouse(params, &s, &sb);
  const Eigen::Vector2d& start = kWarehouseStart;
  // Serpentine through aisles 0-3 with U-turns (radius = half the aisle pitch).
  const double radius = 2.35, omega = speed / radius;
  sb.Param("omega", omega);
  TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
  b.Hold(1.0);
  const double ramp_time = speed / 0.8;
  const double ramp_distance = 0.5 * speed * ramp_time;
  b.Ramp(speed, ramp_time);
  b.StraightDistance(50.0 - ramp_distance);
  for (int aisle = 1; aisle < 4; ++aisle) {
    b.Turn(aisle % 2 == 1 ? kPi : -kPi, omega);
    b.StraightDistance(aisle == 3 ? 50.0 - ramp_distance : 50.0);
  }
  b.Ramp(0.0, ramp_time);
  b.Hold(1.0);
  s.description = "Warehouse: 60 m x 40 m hall, 8 pallet racks, " + std::to_string(s.map.reflectors.size()) +
                  " reflectors on rack uprights and walls in a near-regular layout; serpentine drive through "
                  "4 aisles at " + FormatNumber(speed) + " m/s with 180 deg turns.";
  return Finish(std::move(s), b, params);
}

StatusOr<Scenario> MakeSoakEight(const ScenarioParams& params) {
  Scenario s = BaseScenario("soak_eight", params);
  SceneBuilder sb(&s);
  const double speed = SetUpWarehouse(params, &s, &sb);
  // One lap of a figure of eight that starts and ends at speed at the same
  // pose, so that `reflo soak` can drive it for days: east along aisle 0,
  // around rack 1 to the left (aisle 1 west, back to aisle 0), east again,
  // around rack 0 to the right (the wall aisle west, back to aisle 0). Both
  // loops close whatever the turns' shape: their two U-turns mirror each
  // other and their straights are equal. The straights are stretched so that
  // the lap lasts a whole number of scans.
  const Eigen::Vector2d& start = kWarehouseStart;
  const double omega_left = speed / 2.35, omega_right = speed / 2.2;
  sb.Param("omega", omega_left);
  auto lap = [&](double straight) {
    TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
    b.Add(MotionSegment{straight / speed, speed, speed, 0.0, 0.0});
    b.Turn(kPi, omega_left);
    b.StraightDistance(straight);
    b.Turn(kPi, omega_left);
    b.StraightDistance(straight);
    b.Turn(-kPi, omega_right);
    b.StraightDistance(straight);
    b.Turn(-kPi, omega_right);
    return b;
  };
  const double period = 1.0 / s.scanner.rate_hz;
  const double first = lap(50.0).duration();
  const double stretch = (std::ceil(first / period - 1e-9) * period - first) * speed / 4.0;
  const TrajectoryBuilder b = lap(50.0 + stretch);
  sb.Param("lap_s", b.duration());
  s.description = "Soak lap: the warehouse hall, a figure of eight around racks 0 and 1 at " + FormatNumber(speed) +
                  " m/s (" + FormatNumber(b.duration()) + " s, a whole number of scans; ends where it starts, at "
                  "speed), for `reflo soak` to drive again and again.";
  return Finish(std::move(s), b, params);
}

StatusOr<Scenario> MakeMount(const std::string& name, const ScenarioParams& params, bool turns) {
  Scenario s = BaseScenario(name, params);
  SceneBuilder sb(&s);
  s.true_mount.T_vehicle_lidar = Pose2(0.45, -0.08, DegToRad(2.5));
  s.nominal_mount.T_vehicle_lidar = Pose2(0.45, -0.08, 0.0);
  const double speed = params.speed > 0.0 ? params.speed : 1.0;
  sb.Param("speed", speed);
  // A 24 m x 14 m hall with reflectors on the walls and two free-standing posts.
  sb.AddPolygon({0.0, 0.0, 24.0, 0.0, 24.0, 14.0, 0.0, 14.0}, 0.5);
  sb.AddBox(9.0, 13.2, 13.0, 14.0, 0.3);
  int id = 1;
  for (double x : {2.0, 6.0, 10.0, 14.0, 18.0, 22.0}) sb.AddReflector(id++, x, kMountGap);
  for (double x : {3.0, 7.0, 15.0, 19.0, 23.0}) sb.AddReflector(id++, x, 14.0 - kMountGap);
  sb.AddReflector(id++, 11.0, 13.2 - kMountGap);
  for (double y : {4.0, 10.0}) sb.AddReflector(id++, kMountGap, y);
  for (double y : {3.5, 7.0, 10.5}) sb.AddReflector(id++, 24.0 - kMountGap, y);
  sb.AddReflector(id++, 12.0, 7.0);
  sb.AddReflector(id++, 22.0, 12.5);
  const Eigen::Vector2d start = turns ? Eigen::Vector2d(5.375, 3.0) : Eigen::Vector2d(3.0, 5.0);
  FlagInitNear(&s, start, 8.0);
  TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
  b.Hold(1.0);
  const double ramp_time = speed / 0.8;
  if (turns) {
    // One lap counter-clockwise, then the same lap driven in reverse
    // (clockwise yaw rate), so the scanner turns both ways.
    const double omega = 0.5 * speed;  // rad/s: corner radius 2 m
    sb.Param("omega", omega);
    b.Ramp(speed, ramp_time);
    Lap(&b, 12.0, 4.0, 1.0, omega);
    b.Ramp(0.0, ramp_time);
    b.Hold(1.0);
    b.Ramp(-speed, ramp_time);
    for (int k = 0; k < 2; ++k) {
      b.Turn(-kPi / 2.0, omega);
      b.StraightDistance(4.0);
      b.Turn(-kPi / 2.0, omega);
      b.StraightDistance(12.0);
    }
    b.Ramp(0.0, ramp_time);
  } else {
    for (int k = 0; k < 2; ++k) {
      for (double v : {speed, -speed}) {
        const double ramp_distance = 0.5 * speed * ramp_time;
        b.Ramp(v, ramp_time);
        b.StraightDistance(17.0 - 2.0 * ramp_distance);
        b.Ramp(0.0, ramp_time);
        b.Hold(0.5);
      }
    }
  }
  b.Hold(1.0);
  s.description = std::string("Mounting calibration drive ") + (turns ? "with turns" : "without turns") +
                  ": LiDAR truly at (0.45 m, -0.08 m, 2.5 deg) in the vehicle frame, nominal (0.45, -0.08, 0); " +
                  std::to_string(s.map.reflectors.size()) + " reflectors in a 24 m x 14 m hall.";
  return Finish(std::move(s), b, params);
}

StatusOr<Scenario> MakeSite(const ScenarioParams& params) {
  Scenario s = BaseScenario("site", params);
  SceneBuilder sb(&s);
  Rng layout(kLayoutSeed + 1);
  s.true_mount.T_vehicle_lidar = Pose2(0.50, 0.02, DegToRad(1.0));
  s.nominal_mount.T_vehicle_lidar = Pose2(0.50, 0.0, 0.0);
  const double speed = params.speed > 0.0 ? params.speed : 1.2;
  const double duration = params.duration_s > 0.0 ? params.duration_s : 600.0;
  const double survey_sigma = 0.015;  // m, per axis: the map handed over is a tape-measure survey
  sb.Param("speed", speed);
  sb.Param("survey_sigma_m", survey_sigma);
  // A 40 m x 30 m hall, two racks, ten columns, 100 reflectors.
  sb.AddPolygon({0.0, 0.0, 40.0, 0.0, 40.0, 30.0, 0.0, 30.0}, 0.5);
  sb.AddBox(8.0, 9.4, 32.0, 10.6, 0.4);
  sb.AddBox(8.0, 19.4, 32.0, 20.6, 0.4);
  int id = 1;
  auto jitter = [&]() { return layout.Uniform(-0.05, 0.05); };
  for (int j = 0; j < 10; ++j) {
    sb.AddReflector(id++, 2.0 + 4.0 * j + jitter(), kMountGap);
    sb.AddReflector(id++, 2.0 + 4.0 * j + jitter(), 30.0 - kMountGap);
  }
  for (int j = 0; j < 7; ++j) {
    sb.AddReflector(id++, kMountGap, 3.0 + 4.0 * j + jitter());
    sb.AddReflector(id++, 40.0 - kMountGap, 3.0 + 4.0 * j + jitter());
  }
  const double columns[10][2] = {{12, 2.5},  {20, 2.5}, {28, 2.5},  {12, 27.5}, {20, 27.5},
                                 {28, 27.5}, {37.5, 10}, {37.5, 20}, {2.5, 10},  {2.5, 20}};
  for (const auto& c : columns) {
    sb.AddPillar(c[0], c[1], 0.25, 0.45);
    sb.AddReflector(id++, c[0] - 0.25 - kMountGap, c[1]);
    sb.AddReflector(id++, c[0] + 0.25 + kMountGap, c[1]);
  }
  for (double yc : {10.0, 20.0}) {
    for (int face = -1; face <= 1; face += 2) {
      for (int j = 0; j < 9; ++j) sb.AddReflector(id++, 9.0 + 2.6 * j + jitter(), yc + face * (0.6 + kMountGap));
    }
    sb.AddReflector(id++, 8.0 - kMountGap, yc);
    sb.AddReflector(id++, 32.0 + kMountGap, yc);
  }
  for (const auto& p : {std::pair{3.0, 15.0}, {37.0, 15.0}, {20.0, 12.5}, {20.0, 17.5}, {16.0, 27.5}, {24.0, 2.5}}) {
    sb.AddReflector(id++, p.first, p.second);
  }
  // The map is the survey: every reflector off by N(0, survey_sigma) per axis.
  Rng survey(StreamSeed(params.seed, 30));
  for (Reflector& r : s.map.reflectors) r.position += Eigen::Vector2d(survey.Normal(survey_sigma), survey.Normal(survey_sigma));
  const Eigen::Vector2d start(8.0 - 0.5 * speed * speed / 0.8, 15.0);
  FlagInitNear(&s, Eigen::Vector2d(8.0, 15.0), 10.0);
  // Figure-of-eight laps: counter-clockwise round rack 2, clockwise round rack 1.
  const double omega = speed / 3.0;  // rad/s: corner radius 3 m
  sb.Param("omega", omega);
  TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
  b.Hold(1.0);
  b.Ramp(speed, speed / 0.8);
  for (int lap = 0; b.duration() < duration; ++lap) Lap(&b, 24.0, 4.0, lap % 2 == 0 ? 1.0 : -1.0, omega);
  b.Ramp(0.0, speed / 0.8);
  b.Hold(1.0);
  s.description = "Refinement site: 40 m x 30 m hall, 2 racks, 10 columns, 100 reflectors; the map is a survey "
                  "with 15 mm (1-sigma per axis) errors; LiDAR truly at (0.50, 0.02, 1.0 deg), nominal "
                  "(0.50, 0, 0); figure-of-eight laps at " + FormatNumber(speed) + " m/s for " +
                  FormatNumber(duration) + " s.";
  ScenarioParams clip = params;
  clip.duration_s = duration;
  return Finish(std::move(s), b, clip);
}

}  // namespace reflo::sim::internal
