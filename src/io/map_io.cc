// Map format dispatch by extension and the rules every format shares.
#include "reflo/io/map_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <unordered_set>

#include "map_internal.h"
#include "reflo/io/atomic_file.h"
#include "text_util.h"

namespace reflo {

namespace io_internal {

Status CheckReflector(const std::string& path, long line, const Reflector& r,
                      std::unordered_map<int, long>* first_line) {
  if (r.id <= 0) return InputError(path, line, "reflector id " + std::to_string(r.id) + " is not positive");
  if (!std::isfinite(r.position.x()) || !std::isfinite(r.position.y())) {
    return InputError(path, line, "reflector " + std::to_string(r.id) + " has a non-finite coordinate");
  }
  // Beyond any site (and beyond what the mm formats can round to integers).
  constexpr double kMaxCoordinate = 1e6;  // m
  if (std::fabs(r.position.x()) > kMaxCoordinate || std::fabs(r.position.y()) > kMaxCoordinate) {
    return InputError(path, line,
                      "reflector " + std::to_string(r.id) + " lies more than 1000 km from the origin");
  }
  if (!(r.radius > 0.0) || !std::isfinite(r.radius)) {
    return InputError(path, line, "reflector " + std::to_string(r.id) + " radius must be a positive number");
  }
  auto [it, inserted] = first_line->emplace(r.id, line);
  if (!inserted) {
    return InputError(path, line,
                      "duplicate reflector id " + std::to_string(r.id) +
                          (it->second > 0 ? " (first at line " + std::to_string(it->second) + ")" : ""));
  }
  return Status::Ok();
}

Status CheckMap(const std::string& path, const ReflectorMap& map, int min_reflectors) {
  if (static_cast<int>(map.reflectors.size()) < min_reflectors) {
    return InputError(path, 0,
                      "has " + std::to_string(map.reflectors.size()) + " reflectors; a map needs at least " +
                          std::to_string(min_reflectors));
  }
  return Status::Ok();
}

}  // namespace io_internal

namespace {

enum class MapFormat { kYaml, kSorla, kImk, kUnknown };

MapFormat FormatOf(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return MapFormat::kUnknown;
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "yaml" || ext == "yml") return MapFormat::kYaml;
  if (ext == "txt") return MapFormat::kSorla;
  if (ext == "imk") return MapFormat::kImk;
  return MapFormat::kUnknown;
}

}  // namespace

StatusOr<ReflectorMap> ReadMap(const std::string& path) { return ReadMap(path, io_internal::kMinReflectors); }

StatusOr<ReflectorMap> ReadMap(const std::string& path, int min_reflectors) {
  const MapFormat format = FormatOf(path);
  if (format == MapFormat::kUnknown) {
    return io_internal::InputError(path, 0, "unknown map extension (expected .yaml, .yml, .txt or .imk)");
  }
  Status s = io_internal::CheckInputFile(path);
  if (!s.ok()) return s;
  switch (format) {
    case MapFormat::kYaml:
      return io_internal::ReadYamlMap(path, min_reflectors);
    case MapFormat::kSorla:
      return io_internal::ReadSorlaMap(path, min_reflectors);
    default:
      return io_internal::ReadImkMap(path, min_reflectors);
  }
}

namespace {

// Adds the comments to a formatted map: header lines after the first line
// (YAML) or after the leading '#' block, reflector comments after each row.
std::string WithComments(const std::string& text, MapFormat format, const MapComments& c) {
  if (c.header.empty() && c.reflectors.empty()) return text;
  std::string out;
  size_t pos = 0, row = 0;
  bool header_done = false;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    const bool is_comment = !line.empty() && line[0] == '#';
    if (!header_done && (format == MapFormat::kYaml ? !out.empty() : !is_comment)) {
      for (const auto& h : c.header) out += "# " + h + "\n";
      header_done = true;
    }
    const bool is_row = format == MapFormat::kYaml ? line.rfind("  - {", 0) == 0 : (!is_comment && !line.empty());
    if (is_row && row < c.reflectors.size() && !c.reflectors[row].empty()) {
      out += format == MapFormat::kYaml ? line + "   # " + c.reflectors[row] + "\n"
                                        : line + "\n# " + c.reflectors[row] + "\n";
    } else {
      out += line + "\n";
    }
    if (is_row) ++row;
  }
  if (!header_done) {
    for (const auto& h : c.header) out += "# " + h + "\n";
  }
  return out;
}

std::string FormatImkMap(const ReflectorMap& map) {
  std::string out = "; globID x_mm y_mm type subtype size_mm layer\n";
  char row[128];
  for (const Reflector& r : map.reflectors) {
    std::snprintf(row, sizeof(row), "%d %lld %lld 0 0 %lld 1\n", r.id, std::llround(r.position.x() * 1000.0),
                  std::llround(r.position.y() * 1000.0), std::llround(r.radius * 2000.0));
    out += row;
  }
  return out;
}

Status CheckWritable(const std::string& path, const ReflectorMap& map) {
  // Refuse to write a map the readers would reject.
  std::unordered_map<int, long> seen;
  for (const Reflector& r : map.reflectors) {
    Status s = io_internal::CheckReflector(path, 0, r, &seen);
    if (!s.ok()) return s;
  }
  Status s = io_internal::CheckMap(path, map);
  if (!s.ok()) return s;
  if (!(map.reflector_radius > 0.0) || !std::isfinite(map.reflector_radius)) {
    return io_internal::InputError(path, 0, "reflector_radius must be a positive number");
  }
  return Status::Ok();
}

}  // namespace

Status WriteMap(const std::string& path, const ReflectorMap& map) {
  const MapFormat format = FormatOf(path);
  if (format == MapFormat::kUnknown || format == MapFormat::kImk) {
    return io_internal::InputError(path, 0, "cannot write this map format (expected .yaml, .yml or .txt)");
  }
  Status s = CheckWritable(path, map);
  if (!s.ok()) return s;
  return WriteFileAtomically(
      path, format == MapFormat::kYaml ? io_internal::FormatYamlMap(map) : io_internal::FormatSorlaMap(map));
}

Status WriteMap(const std::string& path, const ReflectorMap& map, const MapComments& comments) {
  const MapFormat format = FormatOf(path);
  if (format == MapFormat::kUnknown) {
    return io_internal::InputError(path, 0, "cannot write this map format (expected .yaml, .yml, .txt or .imk)");
  }
  Status s = CheckWritable(path, map);
  if (!s.ok()) return s;
  const std::string text = format == MapFormat::kYaml    ? io_internal::FormatYamlMap(map)
                           : format == MapFormat::kSorla ? io_internal::FormatSorlaMap(map)
                                                         : FormatImkMap(map);
  return WriteFileAtomically(path, WithComments(text, format, comments));
}

}  // namespace reflo
