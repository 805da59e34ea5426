// Native YAML maps (interfaces.md section 4).
#include <cmath>

#include "map_internal.h"
#include "text_util.h"
#include "yaml_util.h"

namespace reflo::io_internal {

StatusOr<ReflectorMap> ReadYamlMap(const std::string& path, int min_reflectors) {
  Status s = CheckVersionLine(path, kMapHeader);
  if (!s.ok()) return s;
  auto root = LoadYaml(path);
  if (!root.ok()) return root.status();
  const YAML::Node& doc = *root;
  s = CheckKeys(path, doc, "the map", {"frame", "reflector_radius", "reflectors"});
  if (!s.ok()) return s;
  ReflectorMap map;
  if (doc["frame"]) {
    if (!doc["frame"].IsScalar() || doc["frame"].Scalar().empty()) {
      return InputError(path, LineOf(doc["frame"]), "'frame' must be a non-empty name");
    }
    map.frame = doc["frame"].Scalar();
  }
  if (doc["reflector_radius"]) {
    s = ReadNumber(path, doc, "reflector_radius", &map.reflector_radius);
    if (s.ok() && !(map.reflector_radius > 0.0)) {
      s = InputError(path, LineOf(doc["reflector_radius"]), "'reflector_radius' must be positive");
    }
    if (!s.ok()) return s;
  }
  const YAML::Node list = doc["reflectors"];
  if (!list) return InputError(path, 0, "missing 'reflectors'");
  if (!list.IsSequence() && !list.IsNull()) {
    return InputError(path, LineOf(list), "'reflectors' must be a list");
  }
  std::unordered_map<int, long> seen;
  for (const YAML::Node& item : list) {
    const long line = LineOf(item);
    s = CheckKeys(path, item, "a reflector", {"id", "x", "y", "radius", "init"});
    Reflector r;
    double x = 0.0, y = 0.0;
    if (s.ok()) s = ReadInt(path, item, "id", &r.id);
    if (s.ok()) s = ReadNumber(path, item, "x", &x);
    if (s.ok()) s = ReadNumber(path, item, "y", &y);
    r.radius = map.reflector_radius;
    if (s.ok() && item["radius"]) s = ReadNumber(path, item, "radius", &r.radius);
    if (s.ok() && item["init"]) s = ReadBool(path, item, "init", &r.init);
    r.position = Eigen::Vector2d(x, y);
    if (s.ok()) s = CheckReflector(path, line, r, &seen);
    if (!s.ok()) return s;
    map.reflectors.push_back(r);
  }
  s = CheckMap(path, map, min_reflectors);
  if (!s.ok()) return s;
  return map;
}

std::string FormatYamlMap(const ReflectorMap& map) {
  std::string out = std::string(kMapHeader) + "\nframe: " + map.frame +
                    "\nreflector_radius: " + FormatShortest(map.reflector_radius) +
                    "        # metres, default for every reflector\nreflectors:\n";
  for (const Reflector& r : map.reflectors) {
    out += "  - {id: " + std::to_string(r.id) + ", x: " + FormatShortest(r.position.x()) +
           ", y: " + FormatShortest(r.position.y());
    if (r.radius != map.reflector_radius) out += ", radius: " + FormatShortest(r.radius);
    if (r.init) out += ", init: true";
    out += "}\n";
  }
  return out;
}

}  // namespace reflo::io_internal
