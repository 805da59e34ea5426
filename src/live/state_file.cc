#include "reflo/live/state_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace reflo::live {

Status SaveState(const std::string& path, const SavedState& s) {
  if (path.empty()) return Status::InvalidInput("state file path is empty");
  char text[256];
  const int n = std::snprintf(text, sizeof(text), "# reflo-state 1\n%.6f %.6f %.6f %.7f %d\n", s.stamp,
                              s.T_map_vehicle.x, s.T_map_vehicle.y, s.T_map_vehicle.theta,
                              static_cast<int>(s.status));
  // Written here rather than through reflo_io so that the live library stays
  // free of the file-format module; same recipe: temp file, fsync, rename.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError(path + ": cannot write state: " + std::strerror(errno));
  const bool ok = ::write(fd, text, static_cast<size_t>(n)) == n && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    return Status::IoError(path + ": cannot write state: " + std::strerror(errno));
  }
  return Status::Ok();
}

StatusOr<SavedState> LoadState(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound(path + ": no state file");
  std::string line;
  if (!std::getline(in, line) || line != "# reflo-state 1") {
    return Status::InvalidInput(Where(path, 1) + ": expected '# reflo-state 1'");
  }
  if (!std::getline(in, line)) return Status::InvalidInput(Where(path, 2) + ": missing pose line");
  std::istringstream fields(line);
  SavedState s;
  double x, y, theta;
  int status;
  std::string rest;
  if (!(fields >> s.stamp >> x >> y >> theta >> status) || (fields >> rest) || !std::isfinite(x) ||
      !std::isfinite(y) || !std::isfinite(theta) || status < 0 || status > 5) {
    return Status::InvalidInput(Where(path, 2) + ": expected 'stamp x y theta status'");
  }
  s.T_map_vehicle = Pose2(x, y, theta);
  s.status = static_cast<NavStatus>(status);
  return s;
}

}  // namespace reflo::live
