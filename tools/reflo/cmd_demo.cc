// `reflo demo`: the embedded default. Simulates a short corridor drive whose
// reflectors sit 30 mm away from where the map says, localizes it with the
// nominal map, refines map and mount with Ceres, localizes again with the
// refined ones, and prints what each step achieved against the known truth.
// Each step runs the real subcommand, so the demo shows exactly what a user
// would get from typing it.
#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "command.h"
#include "common_flags.h"
#include "subprocess.h"

namespace reflo::cli {
namespace {

// Reads `"key": number` from the flat JSON object that `reflo evaluate --json` prints.
bool JsonNumber(const std::string& json, const std::string& key, double* value) {
  const std::string needle = "\"" + key + "\"";
  const auto pos = json.find(needle);
  if (pos == std::string::npos) return false;
  const auto colon = json.find(':', pos + needle.size());
  if (colon == std::string::npos) return false;
  char* end = nullptr;
  const double v = std::strtod(json.c_str() + colon + 1, &end);
  if (end == json.c_str() + colon + 1) return false;
  *value = v;
  return true;
}

struct Step {
  std::string title;
  SubprocessResult result;
};

bool RunStep(const std::string& title, const std::vector<std::string>& args, Step* step) {
  std::fprintf(stderr, "demo: %s\n", title.c_str());
  std::string line = "  $ reflo";
  for (const auto& a : args) line += " " + a;
  std::fprintf(stderr, "%s\n", line.c_str());
  step->title = title;
  step->result = RunSelf(args);
  if (step->result.exit_code != 0) {
    std::fprintf(stderr, "demo: step failed (exit %d):\n%s", step->result.exit_code, step->result.err.c_str());
    return false;
  }
  return true;
}

void PrintPoseRow(const char* label, const std::string& json) {
  double mean = 0, rms = 0, max = 0, hmean = 0, hmax = 0, share = 0, fc = 0;
  JsonNumber(json, "mean_mm", &mean);
  JsonNumber(json, "rms_mm", &rms);
  JsonNumber(json, "max_mm", &max);
  JsonNumber(json, "heading_mean_deg", &hmean);
  JsonNumber(json, "heading_max_deg", &hmax);
  JsonNumber(json, "localized_share", &share);
  JsonNumber(json, "false_confidence", &fc);
  std::printf("| %-34s | %8.2f | %8.2f | %8.2f | %7.3f | %7.3f | %6.1f %% | %5.0f |\n", label, mean, rms, max, hmean,
              hmax, 100.0 * share, fc);
}

int RunDemo() {
  std::string dir = FLAGS_out_dir;
  if (dir.empty()) {
    char tmpl[] = "/tmp/reflo-demo-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) return Fail("demo", Status::IoError("cannot create a temporary folder"));
    dir = tmpl;
  } else if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return Fail("demo", Status::IoError(dir + ": cannot create folder"));
  }
  const std::string sim = dir + "/sim";
  const std::string seed = "--seed=" + std::to_string(FLAGS_seed);
  Step step;

  std::printf("reflo demo: corridor drive at 1.4 m/s, navigation reflectors displaced 30 mm from the map, LiDAR yaw 1.5 deg off the drawing\n");
  std::printf("working folder: %s\n\n", dir.c_str());

  if (!RunStep("simulate the drive (scans, nominal map, odometry, truth)",
               {"simulate", "--scenario=demo", "--out_dir=" + sim, seed}, &step)) {
    return 1;
  }
  if (!RunStep("localize with the nominal map and mount (per-scan SVD pose)",
               {"localize", "--map=" + sim + "/map.yaml", "--scans=" + sim + "/scans.log", "--init_map=" + sim + "/init_map.yaml",
                "--mount=" + sim + "/mount.yaml", "--odom=" + sim + "/odom.csv", "--poses_out=" + dir + "/poses_nominal.csv",
                "--can_log=" + dir + "/can_nominal.log"},
               &step)) {
    return 1;
  }
  Step eval_nominal;
  if (!RunStep("evaluate against the truth",
               {"evaluate", "--json", "--poses=" + dir + "/poses_nominal.csv", "--truth=" + sim + "/truth.csv",
                "--map=" + sim + "/map.yaml", "--true_map=" + sim + "/true_map.yaml", "--mount=" + sim + "/mount.yaml",
                "--true_mount=" + sim + "/true_mount.yaml"},
               &eval_nominal)) {
    return 1;
  }

  Step eval_refined;
  bool refined = false;
  if (HasCommand("refine")) {
    refined = RunStep("refine map and mount with Ceres (scans + wheel odometry)",
                      {"refine", "--map=" + sim + "/map.yaml", "--scans=" + sim + "/scans.log", "--init_map=" + sim + "/init_map.yaml",
                       "--mount=" + sim + "/mount.yaml", "--odom=" + sim + "/odom.csv",
                       // The demo scenario's surveyed initialization reflectors hold the map frame.
                       "--fixed=1,2,10,11", "--map_out=" + dir + "/refined_map.yaml", "--mount_out=" + dir + "/refined_mount.yaml",
                       "--report=" + dir + "/refine_report.html"},
                      &step) &&
              RunStep("localize again with the refined map and mount",
                      {"localize", "--map=" + dir + "/refined_map.yaml", "--scans=" + sim + "/scans.log", "--init_map=" + sim + "/init_map.yaml",
                       "--mount=" + dir + "/refined_mount.yaml", "--odom=" + sim + "/odom.csv",
                       "--poses_out=" + dir + "/poses_refined.csv"},
                      &step) &&
              RunStep("evaluate against the truth",
                      {"evaluate", "--json", "--poses=" + dir + "/poses_refined.csv", "--truth=" + sim + "/truth.csv",
                       "--map=" + dir + "/refined_map.yaml", "--true_map=" + sim + "/true_map.yaml",
                       "--mount=" + dir + "/refined_mount.yaml", "--true_mount=" + sim + "/true_mount.yaml"},
                      &eval_refined);
    if (!refined) return 1;
  } else {
    std::fprintf(stderr, "demo: this build has no `reflo refine`; skipping refinement\n");
  }

  std::printf("\nSVD pose error against the simulator's truth\n\n");
  std::printf("| %-34s | mean mm  | RMS mm   | max mm   | hdg mean| hdg max | localized | false |\n", "run");
  std::printf("|%s|----------|----------|----------|---------|---------|-----------|-------|\n",
              std::string(36, '-').c_str());
  PrintPoseRow("nominal map and mount", eval_nominal.result.out);
  if (refined) PrintPoseRow("refined map and mount", eval_refined.result.out);

  double map_rms_before = 0, map_rms_after = 0;
  JsonNumber(eval_nominal.result.out, "map_rms_mm", &map_rms_before);
  if (refined) JsonNumber(eval_refined.result.out, "map_rms_mm", &map_rms_after);
  std::printf("\nmap error against the true reflector positions: RMS %.2f mm (nominal)", map_rms_before);
  if (refined) std::printf(" -> %.2f mm (refined)", map_rms_after);
  std::printf("\n");
  double mx = 0, my = 0, myaw = 0;
  if (refined && JsonNumber(eval_refined.result.out, "mount_x_error_mm", &mx) &&
      JsonNumber(eval_refined.result.out, "mount_y_error_mm", &my) &&
      JsonNumber(eval_refined.result.out, "mount_yaw_error_deg", &myaw)) {
    std::printf("refined mount error: x %.2f mm, y %.2f mm, yaw %.3f deg\n", mx, my, myaw);
    // refine writes why a component stayed at the drawing as a comment in the mount file.
    if (FILE* f = std::fopen((dir + "/refined_mount.yaml").c_str(), "r")) {
      char line[512];
      while (std::fgets(line, sizeof(line), f) != nullptr) {
        const std::string text = line;
        if (text.rfind("# ", 0) == 0 && text.find("held at its prior") != std::string::npos) {
          std::printf("  %s", text.c_str() + 2);
        }
      }
      std::fclose(f);
    }
  }
  std::printf("\nfiles: %s (poses_*.csv, can_nominal.log, refined_map.yaml, refined_mount.yaml, refine_report.html)\n",
              dir.c_str());
  return 0;
}

}  // namespace

REFLO_COMMAND(demo, "simulate, localize, refine and evaluate on the bundled default scenario", {"out_dir", "seed"},
              RunDemo);

}  // namespace reflo::cli
