// LocalizerOptions alone from a reflo config file (config.h has the whole
// file; these read and write only its localizer sections):
//
//   # reflo-config 1
//   extraction: {min_intensity: 800, centre_method: circle_fit}
//   matching:   {method: gated_nearest_neighbour, gate_sigma: 3.5}
//   status:     {max_consecutive_failures: 10}
//
// Sections: extraction, init, motion, matching, solve, refinement, status.
// Every key is optional; unknown sections or keys, wrong types (a string for
// a number, 1.5 for an integer, a list for a section) and values that fail
// LocalizerOptions::Validate() are kInvalidInput naming the file, line and key.
#ifndef REFLO_CONFIG_LOCALIZER_CONFIG_H_
#define REFLO_CONFIG_LOCALIZER_CONFIG_H_

#include <string>

#include "reflo/common/status.h"
#include "reflo/core/localizer_options.h"

namespace reflo {

// Reads `path` and applies it on top of `defaults`. A missing file is kNotFound.
StatusOr<LocalizerOptions> LoadLocalizerConfig(const std::string& path, const LocalizerOptions& defaults = {});

// The same from YAML text; `source` names it in error messages.
StatusOr<LocalizerOptions> ParseLocalizerConfig(const std::string& yaml, const std::string& source,
                                                const LocalizerOptions& defaults = {});

// Every option as YAML that ParseLocalizerConfig reads back to the same values.
std::string DumpLocalizerConfig(const LocalizerOptions& options);

}  // namespace reflo

#endif  // REFLO_CONFIG_LOCALIZER_CONFIG_H_
