// SurveyOptions::Validate (survey_options.h): in reflo_survey_front, without
// Ceres, so that reflo_config can check a `survey:` section.
#include "reflo/survey/survey_options.h"

#include <cmath>

namespace reflo::survey {

Status SurveyOptions::Validate() const {
  Status s = slam.Validate();
  if (!s.ok()) return s;
  for (double v : {anchor_pair_tolerance, anchor_gate, anchor_max_rms, drawing_pair_tolerance, drawing_tolerance}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return Status::InvalidInput(
          "survey options anchor_pair_tolerance, anchor_gate, anchor_max_rms, drawing_pair_tolerance, "
          "drawing_tolerance must be > 0");
    }
  }
  if (min_landmarks < 3) return Status::InvalidInput("survey option min_landmarks must be >= 3");
  return Status::Ok();
}

}  // namespace reflo::survey
