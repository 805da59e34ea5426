// Issue 10's drives, harder than the paper's: the independent simulation in
// which reflo lost lock had yaw-rate ramps at corner entries, U-turns, weak
// geometry (reflectors only behind the vehicle at 8-15 m, 1-2 beams each) and
// dropped scans. Every scenario here uses the realistic scanner
// (UseRealisticScanner), ramps the yaw rate in and out at every corner
// (ScenarioParams::yaw_ramp_s, default 0.3 s), has init reflectors near its
// start and walls for occlusion. They are built to be hard, not to be passed.
#include <cmath>
#include <string>

#include "route.h"
#include "scenario_util.h"
#include "scenarios.h"

namespace reflo::sim::internal {
namespace {

constexpr double kMountGap = 0.045;   // m, reflector centre to its wall (radius + 5 mm bracket)
constexpr double kDefaultRamp = 0.3;  // s, yaw-rate ramp at corner entries and exits
constexpr double kAccel = 1.0;        // m/s^2, speed ramps

double RampOf(const ScenarioParams& p) { return p.yaw_ramp_s > 0.0 ? p.yaw_ramp_s : kDefaultRamp; }

StatusOr<Scenario> FinishRoute(Scenario s, const TrajectoryBuilder& b, const Route& route,
                               const ScenarioParams& params) {
  if (!route.status().ok()) {
    return Status::InvalidInput("scenario " + s.name + ": the layout has no room for these turns at " +
                                FormatNumber(params.speed) + " m/s (" + route.status().message() + ")");
  }
  return Finish(std::move(s), b, params);
}

}  // namespace

StatusOr<Scenario> MakeTurnRamps(const ScenarioParams& params) {
  Scenario s = BaseScenario("turn_ramps", params);
  UseRealisticScanner(&s.scanner);
  SceneBuilder sb(&s);
  const double speed = params.speed > 0.0 ? params.speed : 2.6;
  const double omega = 1.4;  // rad/s, peak yaw rate at every corner (the paper's turn)
  const double ramp = RampOf(params);
  sb.Param("speed", speed);
  sb.Param("omega", omega);
  sb.Param("yaw_ramp_s", ramp);
  // A 28 m x 18 m hall with two 6 m x 6 m blocks (racks, an office): a ring of
  // aisles 4-6 m wide. Reflectors on the outer walls about every 5 m and one
  // on most block faces; across the hall they are 8-12 m away.
  sb.AddPolygon({0.0, 0.0, 28.0, 0.0, 28.0, 18.0, 0.0, 18.0}, 0.5);
  sb.AddBox(6.0, 6.0, 12.0, 12.0, 0.35);
  sb.AddBox(16.0, 6.0, 22.0, 12.0, 0.45);
  sb.AddBox(15.5, 1.0, 18.5, 3.4, 0.6);  // pallets parked in the bottom aisle: the S-bend goes round them
  int id = 1;
  for (double x : {2.0, 7.0, 12.0, 21.0, 26.0}) sb.AddReflector(id++, x, kMountGap);
  for (double x : {3.0, 8.5, 14.0, 19.5, 25.0}) sb.AddReflector(id++, x, 18.0 - kMountGap);
  for (double y : {4.0, 9.0, 14.0}) sb.AddReflector(id++, kMountGap, y);
  for (double y : {3.5, 9.5, 14.5}) sb.AddReflector(id++, 28.0 - kMountGap, y);
  sb.AddReflector(id++, 9.0, 6.0 - kMountGap);    // block A, bottom face
  sb.AddReflector(id++, 12.0 + kMountGap, 8.0);   // block A, right face
  sb.AddReflector(id++, 8.0, 12.0 + kMountGap);   // block A, top face
  sb.AddReflector(id++, 16.0 - kMountGap, 10.0);  // block B, left face
  sb.AddReflector(id++, 20.0, 12.0 + kMountGap);  // block B, top face
  sb.AddReflector(id++, 22.0 + kMountGap, 8.5);   // block B, right face
  const Eigen::Vector2d start(3.0, 3.0);
  FlagInitNear(&s, start, 8.0);

  // Round the hall both ways: left into the middle aisle, three rights round
  // block B, an S-bend (right 45 deg straight into left 45 deg) round the
  // pallets, right into the middle aisle again, left along the top, stop.
  TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
  Route r(&b, start, 0.0, omega, ramp);
  b.Hold(1.0);
  r.Ramp(speed, speed / kAccel);
  r.Corner({14.0, 3.0}, {14.0, 15.0});  // left
  r.Corner({14.0, 15.0}, {25.0, 15.0});  // right
  r.Corner({25.0, 15.0}, {25.0, 3.0});   // right
  r.Corner({25.0, 3.0}, {14.0, 3.0});    // right
  r.Straight(r.at().x() - 22.0);
  r.Turn(-kPi / 4.0);  // S-bend: right then at once left
  r.Turn(kPi / 4.0);
  r.Corner({14.0, r.at().y()}, {14.0, 15.0});  // right
  r.Corner({14.0, 15.0}, {3.0, 15.0});          // left
  r.StopAfter(r.at().x() - 5.0, kAccel);
  b.Hold(0.5);
  s.description = "Fast corners with yaw-rate ramps: " + FormatNumber(speed) + " m/s round a 28 m x 18 m hall "
                  "with two blocks, 6 corners (2 left, 4 right) at up to " + FormatNumber(omega) +
                  " rad/s ramped in and out over " + FormatNumber(ramp) +
                  " s, and an S-bend (right 45 deg into left 45 deg) round parked pallets; " +
                  std::to_string(s.map.reflectors.size()) +
                  " reflectors on the walls and block faces; realistic scanner (drops, rate error, blooming).";
  return FinishRoute(std::move(s), b, r, params);
}

StatusOr<Scenario> MakeUturnSurvey(const ScenarioParams& params) {
  Scenario s = BaseScenario("uturn_survey", params);
  UseRealisticScanner(&s.scanner);
  SceneBuilder sb(&s);
  const double speed = params.speed > 0.0 ? params.speed : 1.0;
  const double radius = 1.25;  // m, U-turn radius
  const double omega = speed / radius;
  const double ramp = RampOf(params);
  sb.Param("speed", speed);
  sb.Param("omega", omega);
  sb.Param("yaw_ramp_s", ramp);
  // A 40 m x 10 m hall, reflectors on both long walls every 8 m (staggered:
  // one every 4 m along the hall), one on each end wall, two rows of columns
  // between the lanes, two of which carry a reflector.
  sb.AddPolygon({0.0, 0.0, 40.0, 0.0, 40.0, 10.0, 0.0, 10.0}, 0.5);
  int id = 1;
  for (double x = 2.0; x < 40.0; x += 8.0) sb.AddReflector(id++, x, kMountGap);
  for (double x = 6.0; x < 40.0; x += 8.0) sb.AddReflector(id++, x, 10.0 - kMountGap);
  sb.AddReflector(id++, kMountGap, 5.5);
  sb.AddReflector(id++, 40.0 - kMountGap, 4.0);
  // Lanes: y = 2, then one U-turn offset higher each time.
  const double lane0 = 2.0;
  const double lane_step = TurnDisplacement(speed, kPi, omega, ramp).y;  // ~2 * radius
  const double pillar_r = 0.2;
  for (double x : {13.0, 26.0}) sb.AddPillar(x, lane0 + 0.5 * lane_step, pillar_r, 0.45);
  for (double x : {10.0, 20.0, 30.0}) sb.AddPillar(x, lane0 + 1.5 * lane_step, pillar_r, 0.45);
  sb.AddReflector(id++, 13.0, lane0 + 0.5 * lane_step - pillar_r - kMountGap);  // faces lane 0
  sb.AddReflector(id++, 20.0, lane0 + 1.5 * lane_step + pillar_r + kMountGap);  // faces lane 2
  const Eigen::Vector2d start(6.0, lane0);
  FlagInitNear(&s, start, 8.0);

  // Three survey legs between x = 6 and x = 34 joined by U-turns (left at the
  // east end, right at the west end), then a stop and a 12 m leg in reverse.
  TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
  Route r(&b, start, 0.0, omega, ramp);
  b.Hold(1.0);
  const double accel = 0.8;  // m/s^2
  r.Ramp(speed, speed / accel);
  r.Straight(34.0 - r.at().x());
  r.Turn(kPi);  // left U-turn
  r.Straight(r.at().x() - 6.0);
  r.Turn(-kPi);  // right U-turn
  r.StopAfter(34.0 - r.at().x(), accel);
  b.Hold(1.0);
  r.Ramp(-speed, speed / accel);
  r.StopAfter(12.0 - 0.5 * speed * speed / accel, accel);  // 12 m of travel in reverse in all
  b.Hold(1.0);
  s.description = "Survey drive with U-turns: " + FormatNumber(speed) + " m/s along a 40 m x 10 m hall in three "
                  "28 m legs joined by 180 deg U-turns of radius " + FormatNumber(radius) + " m (" +
                  FormatNumber(omega) + " rad/s, ramped over " + FormatNumber(ramp) +
                  " s), then 12 m in reverse; " + std::to_string(s.map.reflectors.size()) +
                  " reflectors on the walls (one every 4 m along the hall) and two columns; realistic scanner.";
  return FinishRoute(std::move(s), b, r, params);
}

StatusOr<Scenario> MakeCorridorExit(const ScenarioParams& params) {
  Scenario s = BaseScenario("corridor_exit", params);
  UseRealisticScanner(&s.scanner);
  SceneBuilder sb(&s);
  const double speed = params.speed > 0.0 ? params.speed : 1.5;
  const double omega = 1.0;  // rad/s at the corridor's bend
  const double ramp = RampOf(params);
  sb.Param("speed", speed);
  sb.Param("omega", omega);
  sb.Param("yaw_ramp_s", ramp);
  // Hall A (x 0..10, y -5..5) -> a 2.5 m wide corridor along y = 0 (x 10..30)
  // -> a left bend -> a corridor along x = 28.75 (y 1.25..12) -> hall B
  // (x 20..37.5, y 12..22). No reflector in either corridor.
  const double hw = 1.25;  // m, corridor half-width
  const double xc = 28.75;  // m, centre line of the second corridor
  sb.AddPolygon({0.0, -5.0, 10.0, -5.0, 10.0, -hw, xc + hw, -hw, xc + hw, 12.0, 37.5, 12.0, 37.5, 22.0, 20.0, 22.0,
                 20.0, 12.0, xc - hw, 12.0, xc - hw, hw, 10.0, hw, 10.0, 5.0, 0.0, 5.0},
                0.5);
  // Hall A, 12 reflectors. Seen from the corridor only through its mouth,
  // whose edges hide a reflector at (x, y) once the LiDAR is past
  // x_hide = 10 + 1.25 (10 - x) / (|y| - 1.25): the six on the back wall and
  // on free-standing posts are placed so that each vanishes as its range
  // passes ~14.5 m (|y| = 1.25 + 1.25 (10 - x) / (x + 4.5)), so that for a stretch
  // the only reflectors in view are 3-6 of these, behind the vehicle at 8-15 m
  // with 1-2 beams each. The side and front wall ones vanish at the mouth.
  int id = 1;
  for (double x : {0.0, 1.5, 3.0}) {
    const double y = 1.25 + 1.25 * (10.0 - x) / (x + 4.5);
    for (double side : {-1.0, 1.0}) sb.AddReflector(id++, x + (x == 0.0 ? kMountGap : 0.0), side * y);
  }
  for (double x : {2.0, 7.5}) {
    for (double side : {-1.0, 1.0}) sb.AddReflector(id++, x, side * (5.0 - kMountGap));  // side walls
  }
  for (double side : {-1.0, 1.0}) sb.AddReflector(id++, 10.0 - kMountGap, side * 3.2);  // front wall
  for (double side : {-1.0, 1.0}) sb.AddPillar(6.0, side * 3.8, 0.2, 0.45);  // building columns
  // Hall B, 8 reflectors, all at least 5 m off the corridor's line so that
  // none is in view until the vehicle is near its end.
  for (double x : {22.0, 35.5}) sb.AddReflector(id++, x, 22.0 - kMountGap);
  for (double y : {15.0, 19.0}) {
    sb.AddReflector(id++, 20.0 + kMountGap, y);
    sb.AddReflector(id++, 37.5 - kMountGap, y);
  }
  for (double x : {23.0, 34.5}) sb.AddReflector(id++, x, 12.0 + kMountGap);
  const Eigen::Vector2d start(1.5, 0.0);
  FlagInitNear(&s, start, 7.0);

  // Across hall A into the corridor, round the bend, into hall B; stop; back
  // the same way in reverse into hall A.
  TrajectoryBuilder b(Pose2(start.x(), start.y(), 0.0));
  Route r(&b, start, 0.0, omega, ramp);
  b.Hold(1.0);
  r.Ramp(speed, speed / kAccel);
  r.Corner({xc, 0.0}, {xc, 12.0});
  const Eigen::Vector2d after_bend = r.at();
  const double stop_y = 16.5;
  r.StopAfter(stop_y - r.at().y(), kAccel);
  b.Hold(1.0);
  r.Ramp(-speed, speed / kAccel);
  // Back to where the bend ended; the bend driven backwards (the mirrored
  // turn at -speed) retraces it.
  r.Straight(r.at().y() - after_bend.y());
  r.Turn(-kPi / 2.0);
  r.StopAfter(r.at().x() - 4.0, kAccel);
  b.Hold(1.0);
  s.description = "Leaving a hall down a corridor: " + FormatNumber(speed) + " m/s from hall A (12 reflectors) "
                  "into a 2.5 m wide corridor without reflectors, where for a stretch the only reflectors in "
                  "view are hall A's, behind the vehicle at 8-15 m and 1-2 beams each; then a blind stretch "
                  "(a left bend at " + FormatNumber(omega) +
                  " rad/s, 0-2 in view) until hall B (8 reflectors) comes into view; stop, and back the same "
                  "way in reverse into hall A; realistic scanner.";
  return FinishRoute(std::move(s), b, r, params);
}

}  // namespace reflo::sim::internal
