// `reflo refine` in the `reflo` executable: the refinement is its own
// executable, reflo-refine (cmd_refine.cc), because it is the only part that
// links Ceres and SuiteSparse, and the binary on the vehicle should carry
// neither. main() execs it with the arguments unchanged, so flags, help,
// exit codes and output are exactly those of reflo-refine.
#include "command.h"

namespace reflo::cli {
namespace {

static ExternalCommandRegistrar refine_launcher(
    "refine", "logged scans + map -> refined map + LiDAR mount + report (Ceres)", "reflo-refine");

}  // namespace
}  // namespace reflo::cli
