#include "reflo/sim/scenario.h"

#include <cmath>
#include <functional>
#include <map>

#include "scenarios.h"

namespace reflo::sim {
namespace {

using Factory = std::function<StatusOr<Scenario>(const ScenarioParams&)>;

const std::vector<std::pair<std::string, Factory>>& Factories() {
  using internal::MakeCorridor;
  using internal::MakeDisplaced;
  static const std::vector<std::pair<std::string, Factory>> kFactories = {
      {"init_3", [](const ScenarioParams& p) { return internal::MakeInit(3, p); }},
      {"init_4", [](const ScenarioParams& p) { return internal::MakeInit(4, p); }},
      {"init_5", [](const ScenarioParams& p) { return internal::MakeInit(5, p); }},
      {"corridor", [](const ScenarioParams& p) { return MakeCorridor("corridor", p, 1.4); }},
      {"corridor_0.4", [](const ScenarioParams& p) { return MakeCorridor("corridor_0.4", p, 0.4); }},
      {"corridor_0.7", [](const ScenarioParams& p) { return MakeCorridor("corridor_0.7", p, 0.7); }},
      {"corridor_1.4", [](const ScenarioParams& p) { return MakeCorridor("corridor_1.4", p, 1.4); }},
      {"corridor_2.8", [](const ScenarioParams& p) { return MakeCorridor("corridor_2.8", p, 2.8); }},
      {"corridor_4.2", [](const ScenarioParams& p) { return MakeCorridor("corridor_4.2", p, 4.2); }},
      {"turn_2.6", [](const ScenarioParams& p) { return internal::MakeTurn(p); }},
      {"displaced_0", [](const ScenarioParams& p) { return MakeDisplaced("displaced_0", p, 0.0); }},
      {"displaced_10", [](const ScenarioParams& p) { return MakeDisplaced("displaced_10", p, 10.0); }},
      {"displaced_20", [](const ScenarioParams& p) { return MakeDisplaced("displaced_20", p, 20.0); }},
      {"displaced_30", [](const ScenarioParams& p) { return MakeDisplaced("displaced_30", p, 30.0); }},
      {"recovery", [](const ScenarioParams& p) { return internal::MakeRecovery(p); }},
      {"clutter", [](const ScenarioParams& p) { return internal::MakeClutter(p); }},
      {"warehouse", [](const ScenarioParams& p) { return internal::MakeWarehouse(p); }},
      {"soak_eight", [](const ScenarioParams& p) { return internal::MakeSoakEight(p); }},
      {"mount_turns", [](const ScenarioParams& p) { return internal::MakeMount("mount_turns", p, true); }},
      {"mount_straight",
       [](const ScenarioParams& p) { return internal::MakeMount("mount_straight", p, false); }},
      {"site", [](const ScenarioParams& p) { return internal::MakeSite(p); }},
      {"demo", [](const ScenarioParams& p) { return internal::MakeDemo(p); }},
      {"turn_ramps", [](const ScenarioParams& p) { return internal::MakeTurnRamps(p); }},
      {"uturn_survey", [](const ScenarioParams& p) { return internal::MakeUturnSurvey(p); }},
      {"corridor_exit", [](const ScenarioParams& p) { return internal::MakeCorridorExit(p); }},
      {"survey_site", [](const ScenarioParams& p) { return internal::MakeSurveySite(p); }},
      {"survey_warehouse", [](const ScenarioParams& p) { return internal::MakeSurveyWarehouse(p); }},
  };
  return kFactories;
}

}  // namespace

Status ScenarioParams::Validate() const {
  if (!std::isfinite(duration_s) || duration_s < 0.0 || duration_s > 86400.0) {
    return Status::InvalidInput("duration_s must be in [0, 86400] s (0: scenario default)");
  }
  if (!std::isfinite(speed) || speed < 0.0 || speed > 10.0) {
    return Status::InvalidInput("speed must be in [0, 10] m/s (0: scenario default)");
  }
  if (displacement.has_value() && (!std::isfinite(*displacement) || *displacement < 0.0 || *displacement > 1.0)) {
    return Status::InvalidInput("displacement must be in [0, 1] m");
  }
  if (position < 0 || position > 8) return Status::InvalidInput("position must be 0..8");
  if (!std::isfinite(yaw_ramp_s) || yaw_ramp_s < 0.0 || yaw_ramp_s > 5.0) {
    return Status::InvalidInput("yaw_ramp_s must be in [0, 5] s (0: scenario default)");
  }
  return Status::Ok();
}

std::vector<std::string> ScenarioNames() {
  std::vector<std::string> names;
  for (const auto& f : Factories()) names.push_back(f.first);
  return names;
}

StatusOr<Scenario> MakeScenario(const std::string& name, const ScenarioParams& params) {
  for (const auto& f : Factories()) {
    if (f.first != name) continue;
    const Status valid = params.Validate();
    if (!valid.ok()) return Status::InvalidInput("scenario " + name + ": " + valid.message());
    StatusOr<Scenario> s = f.second(params);
    if (s.ok()) {
      const Status scanner = s->scanner.Validate();
      if (!scanner.ok()) return Status::Internal("scenario " + name + ": " + scanner.message());
    }
    return s;
  }
  std::string list;
  for (const auto& f : Factories()) list += (list.empty() ? "" : ", ") + f.first;
  return Status::NotFound("unknown scenario '" + name + "'; known: " + list);
}

}  // namespace reflo::sim
