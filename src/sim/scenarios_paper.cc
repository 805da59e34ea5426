// The scenarios of the SORLA paper's Section 3: initialization with 3/4/5
// reflectors, the corridor at several speeds, the fast turn, displaced
// reflectors, recovery after a reflector-less corridor, and clutter.
#include <cmath>
#include <string>

#include "scenario_util.h"
#include "scenarios.h"

namespace reflo::sim::internal {
namespace {

// Straight accelerate-cruise-decelerate drive of `distance` m at `speed`.
void DriveStraight(TrajectoryBuilder* b, double speed, double distance) {
  const double accel = std::max(0.8, speed * speed / 14.0);  // m/s^2; 4.2 m/s needs 1.26
  const double ramp_time = std::abs(speed) / accel;
  const double ramp_distance = 0.5 * std::abs(speed) * ramp_time;
  b->Ramp(speed, ramp_time);
  if (distance > 2.0 * ramp_distance) b->StraightDistance(distance - 2.0 * ramp_distance);
  b->Ramp(0.0, ramp_time);
}

// The corridor of the SORLA experiment map (Reflector_Map_12022018_exp.txt):
// two rows about 3.5 m apart along x, ids 1-6 on the right, 10-15 on the left;
// 1, 2, 10, 11 near the start are the initialization reflectors.
void BuildCorridor(Scenario* s) {
  SceneBuilder sb(s);
  struct R { int id; double x, y; };
  const R rows[] = {{1, 1.338, -1.666},  {2, 8.510, -1.728},  {3, 13.280, -1.803}, {4, 20.450, -1.869},
                    {5, 25.260, -1.864}, {6, 29.970, -1.815}, {10, 1.391, 1.785},  {11, 6.162, 1.744},
                    {12, 13.350, 1.703}, {13, 18.100, 1.750}, {14, 25.310, 1.663}, {15, 30.080, 1.650}};
  for (const R& r : rows) sb.AddReflector(r.id, r.x, r.y, r.id == 1 || r.id == 2 || r.id == 10 || r.id == 11);
  sb.MakeInitMapFromFlags();
  // Walls behind the reflector rows, end walls, and some racks/cabinets along them.
  sb.AddPolygon({-4.0, -2.4, 34.0, -2.4, 34.0, 2.3, -4.0, 2.3}, 0.5);
  sb.AddBox(3.0, -2.4, 6.5, -2.0, 0.35);
  sb.AddBox(15.0, -2.4, 18.5, -2.1, 0.6);
  sb.AddBox(8.0, 1.95, 11.5, 2.3, 0.4);
  sb.AddBox(20.5, 1.9, 23.5, 2.3, 0.7);
  sb.AddBox(31.5, -2.4, 33.0, -1.5, 0.5);
}

const int kCorridorNavIds[] = {3, 4, 5, 6, 12, 13, 14, 15};

StatusOr<Scenario> Corridor(const std::string& name, const ScenarioParams& params, double default_speed,
                            const std::string& what) {
  Scenario s = BaseScenario(name, params);
  BuildCorridor(&s);
  const double speed = params.speed > 0.0 ? params.speed : default_speed;
  SceneBuilder sb(&s);
  sb.Param("speed", speed);
  s.description = what + " Straight corridor (the SORLA experiment map, 4 init + 8 navigation reflectors in two "
                         "rows 3.5 m apart), from rest, ramp to " +
                  FormatNumber(speed) + " m/s, cruise, stop; LiDAR 0.30 m ahead of the vehicle origin.";
  TrajectoryBuilder b(Pose2(-1.0, 0.0, 0.0));
  b.Hold(1.0);
  DriveStraight(&b, speed, 29.0);
  b.Hold(0.5);
  return Finish(std::move(s), b, params);
}

}  // namespace

StatusOr<Scenario> MakeInit(int n, const ScenarioParams& params) {
  if (params.position < 0 || params.position > 8) {
    return Status::InvalidInput("scenario init_" + std::to_string(n) + ": position must be 0..8, got " +
                                std::to_string(params.position));
  }
  Scenario s = BaseScenario("init_" + std::to_string(n), params);
  SceneBuilder sb(&s);
  // The paper's initialization reflectors (mm in the paper).
  const double xy[5][2] = {{-1.744, -0.652}, {1.854, -1.838}, {0.784, 0.676}, {-0.636, 0.757}, {-3.850, -1.335}};
  for (int i = 0; i < n; ++i) sb.AddReflector(100 * (i + 1), xy[i][0], xy[i][1], true);
  sb.MakeInitMapFromFlags();
  // The room around the initialization zone, with a cabinet and a door recess.
  sb.AddPolygon({-7.0, -4.5, 6.0, -4.5, 6.0, 4.0, -7.0, 4.0}, 0.5);
  sb.AddBox(-6.5, 2.8, -4.0, 4.0, 0.3);
  sb.AddBox(3.5, -4.5, 5.0, -3.6, 0.7);
  // Nine static vehicle poses spread over the zone, each with every
  // reflector in view and at least 0.4 m from any of them.
  // (The line through (-1.744, -0.652) and (-3.850, -1.335) is avoided: one
  // would hide the other.)
  const double poses[9][3] = {{0.0, -0.5, 0.0},    {-1.0, -0.3, 0.6},  {1.0, -0.8, 1.2},
                              {-2.2, 0.2, -0.4},   {0.5, -0.9, 2.5},   {-1.4, -1.5, -1.57},
                              {1.3, 0.1, 3.0},     {-0.4, -1.1, -2.2}, {-2.8, -0.4, 0.9}};
  const double* p = poses[params.position];
  sb.Param("position", params.position);
  const double duration = params.duration_s > 0.0 ? params.duration_s : 3.0;
  s.description = "Static initialization test: the vehicle stands at pose " + std::to_string(params.position) +
                  " (" + FormatNumber(p[0]) + ", " + FormatNumber(p[1]) + ", " + FormatNumber(p[2]) +
                  " rad) seeing the paper's first " + std::to_string(n) + " initialization reflectors.";
  TrajectoryBuilder b(Pose2(p[0], p[1], p[2]));
  b.Hold(duration);
  ScenarioParams no_clip = params;
  no_clip.duration_s = 0.0;
  return Finish(std::move(s), b, no_clip);
}

StatusOr<Scenario> MakeCorridor(const std::string& name, const ScenarioParams& params, double default_speed) {
  return Corridor(name, params, default_speed, "Paper Sec. 3.2 (speed).");
}

StatusOr<Scenario> MakeDisplaced(const std::string& name, const ScenarioParams& params, double default_mm) {
  const double displacement = params.displacement.has_value() ? *params.displacement : default_mm / 1000.0;
  auto s = Corridor(name, params, 0.4,
                    "Paper Sec. 3.4: every navigation reflector displaced in the world by exactly " +
                        FormatNumber(displacement * 1000.0) + " mm in a random direction (map nominal).");
  if (!s.ok()) return s;
  Rng rng(StreamSeed(params.seed, 10));
  DisplaceWorldReflectors(&*s, std::vector<int>(std::begin(kCorridorNavIds), std::end(kCorridorNavIds)),
                          displacement, &rng);
  SceneBuilder(&*s).Param("displacement_m", displacement);
  return s;
}

StatusOr<Scenario> MakeDemo(const ScenarioParams& params) {
  const double displacement = params.displacement.has_value() ? *params.displacement : 0.030;
  auto s = Corridor("demo", params, 1.4, "reflo demo.");
  if (!s.ok()) return s;
  // The four initialization reflectors (1, 2, 10, 11) are the surveyed ones
  // and stay where the map says: `reflo demo` holds them with --fixed, as a
  // site engineer would, so the refined map keeps the surveyed frame.
  Rng rng(StreamSeed(params.seed, 11));
  DisplaceWorldReflectors(&*s, std::vector<int>(std::begin(kCorridorNavIds), std::end(kCorridorNavIds)),
                          displacement, &rng);
  s->true_mount.T_vehicle_lidar = Pose2(0.45, -0.08, DegToRad(1.5));
  s->nominal_mount.T_vehicle_lidar = Pose2(0.45, -0.08, 0.0);
  SceneBuilder(&*s).Param("displacement_m", displacement);
  const double speed = params.speed > 0.0 ? params.speed : 1.4;
  s->description = "reflo demo: the corridor at " + FormatNumber(speed) + " m/s with every navigation reflector " +
                   FormatNumber(displacement * 1000.0) +
                   " mm away from its mapped position (random directions) and the LiDAR truly at "
                   "(0.45 m, -0.08 m, 1.5 deg), nominal (0.45, -0.08, 0).";
  return s;
}

StatusOr<Scenario> MakeTurn(const ScenarioParams& params) {
  Scenario s = BaseScenario("turn_2.6", params);
  SceneBuilder sb(&s);
  const double speed = params.speed > 0.0 ? params.speed : 2.6;
  const double omega = 1.4;  // rad/s, peak yaw rate in the turn
  sb.Param("speed", speed);
  sb.Param("omega", omega);
  // Leg 1 along +x, a 90 deg left turn at x = 15, leg 2 along +y.
  TrajectoryBuilder b(Pose2(0.0, 0.0, 0.0));
  b.Hold(0.5);
  const double accel = 1.0;  // m/s^2
  b.Ramp(speed, speed / accel);
  const double ramp_distance = 0.5 * speed * speed / accel;
  b.StraightDistance(15.0 - ramp_distance);
  b.Turn(kPi / 2.0, omega);
  const double t_turn_end = b.duration();  // trajectory clock starts at 0
  b.StraightDistance(9.0);
  b.Ramp(0.0, speed / accel);
  b.Hold(0.5);
  auto traj = b.Build();
  if (!traj.ok()) return Status::Internal("turn_2.6: " + traj.status().message());
  // Leg 2 runs along x = xc wherever the turn really ended.
  const double xc = (*traj)->PoseAt(t_turn_end).x;
  const double half = 1.75;  // m, reflector rows either side of the path
  int id = 1;
  for (double x = 1.0; x <= 13.5; x += 5.2) sb.AddReflector(id++, x, half, x < 8.0);
  for (double x = 2.5; x <= xc + half + 0.1; x += 5.0) sb.AddReflector(id++, x, -half, x < 8.0);
  for (double y = 4.0; y <= 22.0; y += 5.0) sb.AddReflector(id++, xc - half, y);
  for (double y = 1.5; y <= 22.0; y += 5.5) sb.AddReflector(id++, xc + half, y);
  sb.MakeInitMapFromFlags();
  const double w = 2.25;  // m, walls either side of the path
  sb.AddPolygon({-3.0, -w, xc + w, -w, xc + w, 26.0, xc - w, 26.0, xc - w, w, -3.0, w}, 0.5);
  sb.AddBox(6.0, -w, 9.0, -w + 0.35, 0.35);
  sb.AddBox(xc + w - 0.4, 8.0, xc + w, 11.0, 0.6);
  s.trajectory = *traj;
  ApplyDuration(&s, params);
  s.description = "Paper Sec. 3.3: drive at " + FormatNumber(speed) + " m/s with a 90 deg left turn at " +
                  FormatNumber(omega) + " rad/s (yaw rate ramped in and out over 0.25 s) in an L-shaped corridor.";
  return s;
}

StatusOr<Scenario> MakeRecovery(const ScenarioParams& params) {
  Scenario s = BaseScenario("recovery", params);
  SceneBuilder sb(&s);
  const double speed = params.speed > 0.0 ? params.speed : 2.0;
  sb.Param("speed", speed);
  sb.Param("cycles", 10.0);
  // The 11.4 m x 6 m area with reflectors on its walls; a 2 m wide, 15 m long
  // corridor leaves its right wall. Through the 2 m opening the area's
  // reflectors stay in view up to about 16.5 m; beyond that the corridor
  // walls hide all of them (the vehicle goes to 23 m).
  const double top = 2.95, bottom = -2.95;
  int id = 1;
  for (double x : {1.5, 4.5, 7.5, 10.5}) sb.AddReflector(id++, x, top, x < 5.0);
  for (double x : {1.0, 4.0, 7.0, 10.0}) sb.AddReflector(id++, x, bottom, x < 5.0);
  sb.AddReflector(id++, 0.05, 2.65);
  sb.AddReflector(id++, 0.05, -2.65);
  sb.AddReflector(id++, 11.35, 2.0);
  sb.AddReflector(id++, 11.35, -2.0);
  sb.MakeInitMapFromFlags();
  sb.AddPolygon({0.0, -3.0, 11.4, -3.0, 11.4, -1.0, 26.4, -1.0, 26.4, 1.0, 11.4, 1.0, 11.4, 3.0, 0.0, 3.0}, 0.5);
  sb.AddBox(5.0, 2.6, 6.5, 3.0, 0.3);
  TrajectoryBuilder b(Pose2(5.0, 0.0, 0.0));
  b.Hold(1.0);
  for (int cycle = 0; cycle < 10; ++cycle) {
    DriveStraight(&b, speed, 18.0);  // to x = 23, deep in the corridor
    b.Hold(0.5);
    DriveStraight(&b, -speed, 18.0);  // reverse back into the area
    b.Hold(0.5);
  }
  s.description = "Paper Sec. 3.5: the vehicle drives 10 times from a reflector area into a corridor whose walls "
                  "hide every reflector, and back out in reverse, at " + FormatNumber(speed) + " m/s.";
  return Finish(std::move(s), b, params);
}

StatusOr<Scenario> MakeClutter(const ScenarioParams& params) {
  auto made = Corridor("clutter", params, 1.4, "Clutter.");
  if (!made.ok()) return made;
  Scenario s = std::move(*made);
  SceneBuilder sb(&s);
  // A person in a safety vest (body + retro-reflective strip facing the path).
  sb.AddPillar(10.2, -1.0, 0.18, 0.4);
  sb.AddSpurious(SurfaceKind::kRetroStrip, 10.0, -1.15, 10.0, -0.85);
  // A vest strip on the left wall, and two shiny metal plates.
  sb.AddSpurious(SurfaceKind::kRetroStrip, 16.0, 2.28, 16.3, 2.28);
  sb.AddSpurious(SurfaceKind::kShinyMetal, 13.0, -2.38, 13.6, -2.38);
  sb.AddSpurious(SurfaceKind::kShinyMetal, 22.0, 1.85, 22.4, 2.05);
  // Building columns.
  sb.AddPillar(6.0, -2.0, 0.2);
  sb.AddPillar(19.0, 1.95, 0.25);
  sb.AddPillar(24.0, -2.0, 0.2);
  // Extra reflectors that are not in the map, and two mapped ones missing.
  sb.AddReflector(901, 11.0, 1.9, false, Placement::kWorldOnly);
  sb.AddReflector(902, 22.0, -1.95, false, Placement::kWorldOnly);
  sb.AddReflector(903, 27.5, 1.95, false, Placement::kWorldOnly);
  std::vector<Reflector> kept;
  for (const Reflector& r : s.world.reflectors) {
    if (r.id != 3 && r.id != 13) kept.push_back(r);
  }
  s.world.reflectors = kept;
  const double speed = params.speed > 0.0 ? params.speed : 1.4;
  s.description = "Clutter: the corridor at " + FormatNumber(speed) +
                  " m/s with a person in a safety vest, a vest strip, two shiny metal plates, three columns, three "
                  "unmapped reflectors (901-903) and two mapped reflectors missing (3, 13).";
  return s;
}

}  // namespace reflo::sim::internal
