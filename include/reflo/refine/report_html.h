// The refinement report: one self-contained HTML file (inline SVG and CSS,
// no external resources) a site engineer can open.
#ifndef REFLO_REFINE_REPORT_HTML_H_
#define REFLO_REFINE_REPORT_HTML_H_

#include <string>
#include <vector>

#include "reflo/core/types.h"
#include "reflo/refine/refine_data.h"
#include "reflo/refine/refiner.h"

namespace reflo::refine {

// The SVD localization of one logged drive, with the nominal map and mount
// and again with the refined ones. NaN marks a scan that was not localized.
struct DriveComparison {
  std::string label;               // e.g. the scan log's file name
  std::vector<double> rms_nominal;  // m, per scan: RMS residual of the matched reflectors
  std::vector<double> rms_refined;  // m
  bool has_truth = false;
  std::vector<double> error_nominal;  // m, per scan: position error against the truth
  std::vector<double> error_refined;  // m
};

struct ReportInputs {
  const RefineResult* result = nullptr;
  const RefineData* data = nullptr;
  const ReflectorMap* nominal_map = nullptr;
  Mount nominal_mount;
  std::vector<std::string> input_files;
  std::vector<DriveComparison> drives;
  double elapsed_s = 0.0;  // s, wall time of the run
};

std::string RenderReportHtml(const ReportInputs& in);

// Mean of the finite values (NaN when there are none).
double FiniteMean(const std::vector<double>& v);

}  // namespace reflo::refine

#endif  // REFLO_REFINE_REPORT_HTML_H_
