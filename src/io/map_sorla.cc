// Legacy SORLA maps (.txt, sorla-files.md section 4) and SICK NAV350 layouts
// (.imk, read only). Both are in millimetres.
#include <cmath>
#include <ctime>
#include <string_view>
#include <vector>

#include "map_internal.h"
#include "text_util.h"

namespace reflo::io_internal {

namespace {

constexpr double kMmToM = 1e-3;

// Fields: 0 id, 1 x_mm, 2 y_mm; `diameter_field` >= 0 names a size_mm column.
Status ParseReflectorRow(const std::string& path, long line, const std::vector<std::string_view>& fields,
                         double default_radius, int diameter_field, Reflector* r) {
  if (!ParseInt(fields[0], &r->id)) {
    return InputError(path, line,
                      "reflector id '" + std::string(fields[0].substr(0, 40)) + "' is not an integer");
  }
  double x_mm, y_mm;
  if (!ParseDouble(fields[1], &x_mm) || !std::isfinite(x_mm)) {
    return InputError(path, line, "x '" + std::string(fields[1].substr(0, 40)) + "' is not a finite number");
  }
  if (!ParseDouble(fields[2], &y_mm) || !std::isfinite(y_mm)) {
    return InputError(path, line, "y '" + std::string(fields[2].substr(0, 40)) + "' is not a finite number");
  }
  r->position = Eigen::Vector2d(x_mm * kMmToM, y_mm * kMmToM);
  r->radius = default_radius;
  if (diameter_field >= 0) {
    double size_mm;
    const std::string_view f = fields[diameter_field];
    if (!ParseDouble(f, &size_mm) || !std::isfinite(size_mm) || size_mm <= 0.0) {
      return InputError(path, line,
                        "size_mm '" + std::string(f.substr(0, 40)) + "' is not a positive number");
    }
    r->radius = 0.5 * size_mm * kMmToM;  // size is the reflector's diameter
  }
  return Status::Ok();
}

}  // namespace

StatusOr<ReflectorMap> ReadSorlaMap(const std::string& path, int min_reflectors) {
  auto lines = LineReader::Open(path);
  if (!lines.ok()) return lines.status();
  ReflectorMap map;
  std::unordered_map<int, long> seen;
  std::vector<std::string_view> fields;
  std::string_view line;
  while ((*lines)->Next(&line)) {
    const std::string_view t = Trim(line);
    if (t.empty() || t[0] == '#') continue;  // the header's row count is not trusted
    const long n = (*lines)->line_number();
    SplitWhitespace(t, &fields);
    if (fields.size() != 3) {
      return InputError(path, n, "expected 3 fields (ID x_mm y_mm), found " + std::to_string(fields.size()));
    }
    Reflector r;
    Status s = ParseReflectorRow(path, n, fields, map.reflector_radius, -1, &r);
    if (s.ok()) s = CheckReflector(path, n, r, &seen);
    if (!s.ok()) return s;
    map.reflectors.push_back(r);
  }
  Status s = (*lines)->status();
  if (s.ok()) s = CheckMap(path, map, min_reflectors);
  if (!s.ok()) return s;
  return map;
}

StatusOr<ReflectorMap> ReadImkMap(const std::string& path, int min_reflectors) {
  auto lines = LineReader::Open(path);
  if (!lines.ok()) return lines.status();
  ReflectorMap map;
  std::unordered_map<int, long> seen;
  std::vector<std::string_view> fields;
  std::string_view line;
  while ((*lines)->Next(&line)) {
    const std::string_view t = Trim(line);
    if (t.empty() || t[0] == '#' || t[0] == ';') continue;
    const long n = (*lines)->line_number();
    SplitWhitespace(t, &fields);
    // globID x_mm y_mm type subtype size_mm [layer ...]; columns after size are not used.
    if (fields.size() < 6) {
      return InputError(path, n,
                        "expected at least 6 fields (globID x_mm y_mm type subtype size_mm), found " +
                            std::to_string(fields.size()));
    }
    for (int i : {3, 4}) {
      double unused;
      if (!ParseDouble(fields[i], &unused) || !std::isfinite(unused)) {
        return InputError(path, n,
                          std::string(i == 3 ? "type" : "subtype") + " '" +
                              std::string(fields[i].substr(0, 40)) + "' is not a number");
      }
    }
    Reflector r;
    Status s = ParseReflectorRow(path, n, fields, map.reflector_radius, 5, &r);
    if (s.ok()) s = CheckReflector(path, n, r, &seen);
    if (!s.ok()) return s;
    map.reflectors.push_back(r);
  }
  Status s = (*lines)->status();
  if (s.ok()) s = CheckMap(path, map, min_reflectors);
  if (!s.ok()) return s;
  return map;
}

std::string FormatSorlaMap(const ReflectorMap& map) {
  char date[16] = "2019-01-01";
  const std::time_t now = std::time(nullptr);
  std::tm tm_utc;
  if (::gmtime_r(&now, &tm_utc) != nullptr) std::strftime(date, sizeof(date), "%Y-%m-%d", &tm_utc);
  std::string out = "#File type: reflector_map\n#Reflector map ID: 001\n#Reflector number: " +
                    std::to_string(map.reflectors.size()) + "\n#Last time changed: " + date +
                    "\n#Ref_ID: x(mm) y(mm)\n";
  char row[96];
  for (const Reflector& r : map.reflectors) {
    std::snprintf(row, sizeof(row), "%d\t%lld\t%lld\n", r.id, std::llround(r.position.x() / kMmToM),
                  std::llround(r.position.y() / kMmToM));
    out += row;
  }
  return out;
}

}  // namespace reflo::io_internal
