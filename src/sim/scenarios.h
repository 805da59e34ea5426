// The scenario factories behind MakeScenario (one per family).
#ifndef REFLO_SRC_SIM_SCENARIOS_H_
#define REFLO_SRC_SIM_SCENARIOS_H_

#include <string>

#include "reflo/sim/scenario.h"

namespace reflo::sim::internal {

StatusOr<Scenario> MakeInit(int n, const ScenarioParams& params);
StatusOr<Scenario> MakeCorridor(const std::string& name, const ScenarioParams& params, double default_speed);
StatusOr<Scenario> MakeDisplaced(const std::string& name, const ScenarioParams& params, double default_mm);
StatusOr<Scenario> MakeDemo(const ScenarioParams& params);
StatusOr<Scenario> MakeTurn(const ScenarioParams& params);
StatusOr<Scenario> MakeRecovery(const ScenarioParams& params);
StatusOr<Scenario> MakeClutter(const ScenarioParams& params);
StatusOr<Scenario> MakeWarehouse(const ScenarioParams& params);
// One closed lap of a figure of eight through the warehouse hall, for `reflo soak`.
StatusOr<Scenario> MakeSoakEight(const ScenarioParams& params);
StatusOr<Scenario> MakeMount(const std::string& name, const ScenarioParams& params, bool turns);
StatusOr<Scenario> MakeSite(const ScenarioParams& params);
// Issue 10's harder drives (scenarios_hard.cc): realistic scanner, ramped corners.
StatusOr<Scenario> MakeTurnRamps(const ScenarioParams& params);
StatusOr<Scenario> MakeUturnSurvey(const ScenarioParams& params);
StatusOr<Scenario> MakeCorridorExit(const ScenarioParams& params);
// Issue 11's survey drives (scenarios_survey.cc).
StatusOr<Scenario> MakeSurveySite(const ScenarioParams& params);
StatusOr<Scenario> MakeSurveyWarehouse(const ScenarioParams& params);

}  // namespace reflo::sim::internal

#endif  // REFLO_SRC_SIM_SCENARIOS_H_
