// Mounting calibration YAML (interfaces.md section 5).
#include "reflo/io/mount_io.h"

#include <cmath>

#include "reflo/io/atomic_file.h"
#include "text_util.h"
#include "yaml_util.h"

namespace reflo {

namespace {
constexpr char kMountHeader[] = "# reflo-mount 1";
}  // namespace

StatusOr<Mount> ReadMount(const std::string& path) {
  using namespace io_internal;
  Status s = CheckVersionLine(path, kMountHeader);
  if (!s.ok()) return s;
  auto root = LoadYaml(path);
  if (!root.ok()) return root.status();
  const YAML::Node& doc = *root;
  s = CheckKeys(path, doc, "the mount", {"lidar_in_vehicle", "sigma"});
  if (!s.ok()) return s;
  const YAML::Node pose = doc["lidar_in_vehicle"];
  if (!pose) return InputError(path, 0, "missing 'lidar_in_vehicle'");
  double x = 0.0, y = 0.0, yaw = 0.0;
  s = CheckKeys(path, pose, "lidar_in_vehicle", {"x", "y", "yaw"});
  if (s.ok()) s = ReadNumber(path, pose, "x", &x);
  if (s.ok()) s = ReadNumber(path, pose, "y", &y);
  if (s.ok()) s = ReadNumber(path, pose, "yaw", &yaw);
  if (!s.ok()) return s;
  Mount mount;
  mount.T_vehicle_lidar = Pose2(x, y, yaw);
  if (const YAML::Node sigma = doc["sigma"]) {
    s = CheckKeys(path, sigma, "sigma", {"x", "y", "yaw"});
    static const char* kKeys[] = {"x", "y", "yaw"};
    for (int i = 0; i < 3 && s.ok(); ++i) {
      s = ReadNumber(path, sigma, kKeys[i], &mount.sigma[i]);
      if (s.ok() && mount.sigma[i] < 0.0) {
        s = InputError(path, LineOf(sigma[kKeys[i]]), std::string("sigma '") + kKeys[i] + "' is negative");
      }
    }
    if (!s.ok()) return s;
    mount.has_sigma = true;
  }
  return mount;
}

Status WriteMount(const std::string& path, const Mount& mount, const std::vector<std::string>& comments) {
  using io_internal::FormatShortest;
  const Pose2& T = mount.T_vehicle_lidar;
  if (!T.allFinite()) return Status::InvalidInput(path + ": mount pose is not finite");
  if (mount.has_sigma && !(mount.sigma.allFinite() && (mount.sigma.array() >= 0.0).all())) {
    return Status::InvalidInput(path + ": mount sigma must be finite and non-negative");
  }
  std::string out = std::string(kMountHeader) + "\n";
  for (std::string c : comments) {
    for (char& ch : c) {
      if (ch == '\n' || ch == '\r') ch = ' ';
    }
    out += "# " + c + "\n";
  }
  out += "lidar_in_vehicle: {x: " + FormatShortest(T.x) + ", y: " + FormatShortest(T.y) +
         ", yaw: " + FormatShortest(T.theta) + "}     # metres, radians: LiDAR pose in the vehicle frame\n";
  if (mount.has_sigma) {
    out += "sigma: {x: " + FormatShortest(mount.sigma.x()) + ", y: " + FormatShortest(mount.sigma.y()) +
           ", yaw: " + FormatShortest(mount.sigma.z()) + "}     # 1-sigma\n";
  }
  return WriteFileAtomically(path, out);
}

}  // namespace reflo
