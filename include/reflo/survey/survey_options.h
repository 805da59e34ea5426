// The knobs of `reflo survey` (survey.h), SI units, each with its default.
// A header of its own, with Validate() in reflo_survey_front (no Ceres), so
// that reflo_config checks a `survey:` section without linking the pipeline.
#ifndef REFLO_SURVEY_SURVEY_OPTIONS_H_
#define REFLO_SURVEY_SURVEY_OPTIONS_H_

#include "reflo/common/status.h"
#include "reflo/survey/slam_options.h"

namespace reflo::survey {

struct SurveyOptions {
  SlamOptions slam;
  // Anchors: recognized when their constellation matches the landmarks with
  // pair lengths within anchor_pair_tolerance and every anchor within anchor_gate.
  double anchor_pair_tolerance = 0.10;  // m
  double anchor_gate = 0.15;            // m
  // ... and refused when the anchors then fit their landmarks worse than
  // this RMS: in a regular layout a drive that missed some anchors can hold
  // a rival triangle of landmarks that fits within the gate (a 30 s drive of
  // the site: 38.6 mm, its map then 31 m off; the whole drive, true: 5.2 mm).
  double anchor_max_rms = 0.025;        // m
  // Drawing: rigid match with pair lengths within drawing_pair_tolerance (a
  // drawing a few cm off), then a reflector takes the id of the drawing's
  // reflector within drawing_tolerance after the fit.
  double drawing_pair_tolerance = 0.12;  // m
  double drawing_tolerance = 0.15;       // m
  // Fewer landmarks than this: the drive cannot determine a map.
  int min_landmarks = 3;

  Status Validate() const;
};

}  // namespace reflo::survey

#endif  // REFLO_SURVEY_SURVEY_OPTIONS_H_
