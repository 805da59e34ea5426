// Reflector maps (interfaces.md section 4): native YAML (.yaml/.yml),
// legacy SORLA (.txt, mm), SICK NAV350 (.imk, read only). Chosen by extension.
#ifndef REFLO_IO_MAP_IO_H_
#define REFLO_IO_MAP_IO_H_

#include <string>
#include <vector>

#include "reflo/common/status.h"
#include "reflo/core/types.h"

namespace reflo {

// Errors name the file and line: duplicate IDs, non-numeric fields, NaN,
// fewer than 3 reflectors, unknown extension, empty or missing file.
// YAML: line 1 must be "# reflo-map 1"; unknown keys are errors; `frame` and
// `reflector_radius` are optional (defaults "map", 0.040 m).
// .txt: '#' lines are skipped anywhere (the header's count is not trusted);
// rows "ID x_mm y_mm" with any whitespace, CRLF or LF; radius = 0.040 m.
// .imk: '#' and ';' comment lines; "globID x_mm y_mm type subtype size_mm
// [layer ...]": size_mm is taken as the reflector's DIAMETER (NAV350's 80 mm
// default size matches reflo's 40 mm default radius); columns after size_mm
// are not used.
StatusOr<ReflectorMap> ReadMap(const std::string& path);
// The same for a file of fewer reflectors than a map needs (survey's --anchors: 2 or more).
StatusOr<ReflectorMap> ReadMap(const std::string& path, int min_reflectors);
// Atomic. .txt writes the five SORLA header lines with the true row count and
// integer mm (rounded); it cannot hold per-reflector radius or init flags.
// .imk cannot be written. Refuses a map the readers would refuse.
Status WriteMap(const std::string& path, const ReflectorMap& map);

// Comments a writer adds: header lines after the format's own header, and one
// comment per reflector (same order as map.reflectors; may be shorter). YAML
// puts a reflector's comment at the end of its line, .txt and .imk on a `#`
// line after its row. With comments, .imk is written too: rows
// "globID x_mm y_mm 0 0 size_mm 1" (size_mm = the diameter, as the reader takes it).
struct MapComments {
  std::vector<std::string> header;
  std::vector<std::string> reflectors;
};
Status WriteMap(const std::string& path, const ReflectorMap& map, const MapComments& comments);

}  // namespace reflo

#endif  // REFLO_IO_MAP_IO_H_
