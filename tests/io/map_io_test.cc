// Reflector maps (interfaces.md section 4): the real SORLA files, round trips,
// malformed input.
#include "reflo/io/map_io.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

const std::string kData = std::string(REFLO_SHARED_DIR) + "/reference/data/";

const Reflector* Find(const ReflectorMap& map, int id) {
  for (const auto& r : map.reflectors) {
    if (r.id == id) return &r;
  }
  return nullptr;
}

struct RealMap {
  const char* file;
  size_t rows;
  int id;
  double x_m, y_m;
};

class RealSorlaMaps : public ::testing::TestWithParam<RealMap> {};

TEST_P(RealSorlaMaps, LoadWithCountedRows) {
  const RealMap& want = GetParam();
  const auto map = ReadMap(kData + want.file);
  ASSERT_TRUE(map.ok()) << map.status().message();
  EXPECT_EQ(map->reflectors.size(), want.rows);
  const Reflector* r = Find(*map, want.id);
  ASSERT_NE(r, nullptr);
  EXPECT_DOUBLE_EQ(r->position.x(), want.x_m);
  EXPECT_DOUBLE_EQ(r->position.y(), want.y_m);
  EXPECT_DOUBLE_EQ(r->radius, 0.040);
  EXPECT_EQ(map->frame, "map");
}

// Rows and coordinates from sorla-files.md section 4 (the headers claim 10, 10, 10, 132).
INSTANTIATE_TEST_SUITE_P(
    Data, RealSorlaMaps,
    ::testing::Values(RealMap{"Reflector_Map_12022018_exp.txt", 12, 1, 1.338, -1.666},
                      RealMap{"Reflector_Map_12022018_exp.txt", 12, 15, 30.080, 1.650},
                      RealMap{"Reflector_map_cali_final.txt", 6, 12, 13.239, 2.466},
                      RealMap{"Reflector_map_calibration_example.txt", 4, 400, -0.636, 0.751},
                      RealMap{"Reflector_map_calibration_example.txt", 4, 100, -1.744, -0.652},
                      RealMap{"Reflector_map_navigation_example.txt", 10, 14, 25.773, 1.576}));

ReflectorMap SampleMap() {
  ReflectorMap map;
  map.frame = "warehouse";
  map.reflector_radius = 0.045;
  map.reflectors = {{1, {1.338, -1.666}, 0.045, false},
                    {2, {8.5101234567, -1.728}, 0.050, true},
                    {300, {-0.000123, 1e-9}, 0.045, true},
                    {4096, {123.456, -78.9}, 0.045, false}};
  return map;
}

TEST(YamlMap, RoundTripIsExact) {
  TempDir dir;
  const ReflectorMap map = SampleMap();
  for (const char* name : {"m.yaml", "m.yml", "M.YAML"}) {
    const std::string path = dir.File(name);
    ASSERT_TRUE(WriteMap(path, map).ok());
    EXPECT_EQ(ReadText(path).rfind("# reflo-map 1\n", 0), 0u);
    const auto back = ReadMap(path);
    ASSERT_TRUE(back.ok()) << back.status().message();
    EXPECT_EQ(back->frame, "warehouse");
    EXPECT_EQ(back->reflector_radius, 0.045);
    ASSERT_EQ(back->reflectors.size(), map.reflectors.size());
    for (size_t i = 0; i < map.reflectors.size(); ++i) {
      EXPECT_EQ(back->reflectors[i].id, map.reflectors[i].id);
      EXPECT_EQ(back->reflectors[i].position, map.reflectors[i].position);  // shortest exact text
      EXPECT_EQ(back->reflectors[i].radius, map.reflectors[i].radius);
      EXPECT_EQ(back->reflectors[i].init, map.reflectors[i].init);
    }
  }
}

TEST(YamlMap, ReadsTheContractExample) {
  TempDir dir;
  const std::string path = WriteText(dir.File("m.yaml"),
                                     "# reflo-map 1\n"
                                     "frame: map\n"
                                     "reflector_radius: 0.040        # metres, default for every reflector\n"
                                     "reflectors:\n"
                                     "  - {id: 1, x: 1.338, y: -1.666}\n"
                                     "  - {id: 2, x: 8.510, y: -1.728, radius: 0.050, init: true}\n"
                                     "  - id: 3\n"
                                     "    x: 13.28\n"
                                     "    y: -1.803\n");
  const auto map = ReadMap(path);
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->reflectors.size(), 3u);
  EXPECT_EQ(map->reflectors[0].radius, 0.040);
  EXPECT_FALSE(map->reflectors[0].init);
  EXPECT_EQ(map->reflectors[1].radius, 0.050);
  EXPECT_TRUE(map->reflectors[1].init);
  EXPECT_EQ(map->reflectors[2].position.x(), 13.28);
}

struct BadYaml {
  const char* name;
  const char* text;
  long line;
};

class YamlMapMalformed : public ::testing::TestWithParam<BadYaml> {};

TEST_P(YamlMapMalformed, NamesFileAndLine) {
  TempDir dir;
  const std::string path = WriteText(dir.File("bad.yaml"), GetParam().text);
  const auto map = ReadMap(path);
  EXPECT_TRUE(IsInputError(map.status(), path, GetParam().line)) << GetParam().name;
}

#define R3 "  - {id: 1, x: 0, y: 0}\n  - {id: 2, x: 1, y: 0}\n  - {id: 3, x: 0, y: 1}\n"
INSTANTIATE_TEST_SUITE_P(
    Cases, YamlMapMalformed,
    ::testing::Values(
        BadYaml{"no_version", "frame: map\nreflectors:\n" R3, 1},
        BadYaml{"wrong_version", "# reflo-map 2\nreflectors:\n" R3, 1},
        BadYaml{"unknown_top_key", "# reflo-map 1\nframe: map\ncolour: red\nreflectors:\n" R3, 3},
        BadYaml{"unknown_reflector_key", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: 0, z: 1}\n", 6},
        BadYaml{"duplicate_id", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 2, x: 5, y: 5}\n", 6},
        BadYaml{"non_number", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: 1.2x, y: 5}\n", 6},
        BadYaml{"nan", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: .nan, y: 5}\n", 6},
        BadYaml{"nan_text", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: nan, y: 5}\n", 6},
        BadYaml{"missing_y", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: 1}\n", 6},
        BadYaml{"zero_id", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 0, x: 1, y: 1}\n", 6},
        BadYaml{"negative_id", "# reflo-map 1\nreflectors:\n" R3 "  - {id: -4, x: 1, y: 1}\n", 6},
        BadYaml{"fractional_id", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4.5, x: 1, y: 1}\n", 6},
        BadYaml{"negative_radius", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: 1, y: 1, radius: -1}\n",
                6},
        BadYaml{"bad_init", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: 1, y: 1, init: maybe}\n", 6},
        BadYaml{"bad_default_radius", "# reflo-map 1\nreflector_radius: 0\nreflectors:\n" R3, 2},
        BadYaml{"syntax_error", "# reflo-map 1\nreflectors:\n" R3 "  - {id: 4, x: 1, y: 1\n", 7},
        BadYaml{"not_a_list", "# reflo-map 1\nreflectors: 5\n", 2},
        BadYaml{"two_reflectors",
                "# reflo-map 1\nreflectors:\n  - {id: 1, x: 0, y: 0}\n  - {id: 2, x: 1, y: 0}\n", 0},
        BadYaml{"no_reflectors_key", "# reflo-map 1\nframe: map\n", 0}),
    [](const auto& info) { return std::string(info.param.name); });
#undef R3

TEST(SorlaMap, RoundTripWritesTrueCountAndIntegerMm) {
  TempDir dir;
  const std::string path = dir.File("m.txt");
  ReflectorMap map = SampleMap();
  map.reflectors[1].position = {8.5104, -1.7286};  // rounds to 8510, -1729
  ASSERT_TRUE(WriteMap(path, map).ok());
  const std::string text = ReadText(path);
  EXPECT_EQ(
      text.rfind(
          "#File type: reflector_map\n#Reflector map ID: 001\n#Reflector number: 4\n#Last time changed: ", 0),
      0u)
      << text;
  EXPECT_NE(
      text.find("\n#Ref_ID: x(mm) y(mm)\n1\t1338\t-1666\n2\t8510\t-1729\n300\t0\t0\n4096\t123456\t-78900\n"),
      std::string::npos)
      << text;
  const auto back = ReadMap(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->reflectors.size(), 4u);
  EXPECT_DOUBLE_EQ(back->reflectors[0].position.x(), 1.338);
  EXPECT_DOUBLE_EQ(back->reflectors[3].position.y(), -78.9);
}

TEST(SorlaMap, CrlfSpacesNoFinalNewlineAndWrongHeaderCount) {
  TempDir dir;
  const std::string path = WriteText(dir.File("m.txt"),
                                     "#File type: reflector_map\r\n#Reflector number: 99\r\n"
                                     "1   1338   -1666\r\n\r\n2\t8510\t-1728\r\n  3 13280.5 -1803");
  const auto map = ReadMap(path);
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->reflectors.size(), 3u);
  EXPECT_DOUBLE_EQ(map->reflectors[2].position.x(), 13.2805);
}

struct BadText {
  const char* name;
  const char* row;  // line 5
};

class SorlaMapMalformed : public ::testing::TestWithParam<BadText> {};

TEST_P(SorlaMapMalformed, NamesFileAndLine) {
  TempDir dir;
  const std::string path = WriteText(
      dir.File("bad.txt"),
      std::string("#File type: reflector_map\n1\t0\t0\n2\t1000\t0\n3\t0\t1000\n") + GetParam().row + "\n");
  EXPECT_TRUE(IsInputError(ReadMap(path).status(), path, 5)) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(Cases, SorlaMapMalformed,
                         ::testing::Values(BadText{"two_fields", "4\t1000"},
                                           BadText{"four_fields", "4\t1\t2\t3"},
                                           BadText{"text_id", "four\t1\t2"},
                                           BadText{"fractional_id", "4.5\t1\t2"},
                                           BadText{"zero_id", "0\t1\t2"}, BadText{"negative_id", "-4\t1\t2"},
                                           BadText{"duplicate_id", "2\t5\t5"},
                                           BadText{"junk_x", "4\t1.2x\t2"}, BadText{"nan_y", "4\t1\tnan"},
                                           BadText{"inf_x", "4\tinf\t2"}, BadText{"far_away", "4\t1e300\t2"}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(SorlaMap, FileLevelErrors) {
  TempDir dir;
  const std::string two = WriteText(dir.File("two.txt"), "#h\n1\t0\t0\n2\t1\t1\n");
  EXPECT_TRUE(IsInputError(ReadMap(two).status(), two, 0));
  const std::string header_only = WriteText(dir.File("h.txt"), "#File type: reflector_map\n");
  EXPECT_TRUE(IsInputError(ReadMap(header_only).status(), header_only, 0));
  const std::string empty = WriteText(dir.File("empty.txt"), "");
  EXPECT_TRUE(IsInputError(ReadMap(empty).status(), empty, 0));
  const std::string missing = dir.File("missing.txt");
  EXPECT_EQ(ReadMap(missing).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadMap(missing).status().message().rfind(missing, 0), 0u);
  const std::string folder = dir.File("folder.txt");
  ASSERT_EQ(::mkdir(folder.c_str(), 0755), 0);
  EXPECT_TRUE(IsInputError(ReadMap(folder).status(), folder, 0));
  ::rmdir(folder.c_str());
  const std::string csv = WriteText(dir.File("map.csv"), "1,2,3\n");
  EXPECT_TRUE(IsInputError(ReadMap(csv).status(), csv, 0));
  EXPECT_TRUE(IsInputError(ReadMap(dir.File("noext")).status(), dir.File("noext"), 0));
}

TEST(ImkMap, ReadsLayoutWithCommentsAndDiameter) {
  TempDir dir;
  const std::string path = WriteText(dir.File("layout.imk"),
                                     "; NAV350 layout\r\n# globID x y type subtype size layer\r\n"
                                     "1 1338 -1666 1 0 80 0\r\n"
                                     "2\t8510\t-1728\t1\t0\t100\t1\textra\r\n"
                                     "3 13280 -1803 1 0 80\r\n");
  const auto map = ReadMap(path);
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->reflectors.size(), 3u);
  EXPECT_DOUBLE_EQ(map->reflectors[0].position.x(), 1.338);
  EXPECT_DOUBLE_EQ(map->reflectors[0].radius, 0.040);  // size_mm is the diameter
  EXPECT_DOUBLE_EQ(map->reflectors[1].radius, 0.050);
}

TEST(MapFile, TwoReflectorsAreAMapOnlyWhereFewerAreAsked) {
  // survey's --anchors takes 2 surveyed reflectors; a navigation map needs 3. Every format.
  TempDir dir;
  const std::string yaml = WriteText(dir.File("a.yaml"), "# reflo-map 1\nreflectors:\n  - {id: 1, x: 1.0, y: 2.0}\n"
                                                       "  - {id: 7, x: 4.0, y: 2.5}\n");
  const std::string txt = WriteText(dir.File("a.txt"), "1 1000 2000\n7 4000 2500\n");
  const std::string imk = WriteText(dir.File("a.imk"), "1 1000 2000 1 0 80\n7 4000 2500 1 0 80\n");
  for (const std::string& path : {yaml, txt, imk}) {
    const auto strict = ReadMap(path);
    EXPECT_TRUE(IsInputError(strict.status(), path, 0)) << strict.status().message();
    EXPECT_NE(strict.status().message().find("at least 3"), std::string::npos) << strict.status().message();
    const auto two = ReadMap(path, 2);
    ASSERT_TRUE(two.ok()) << path << ": " << two.status().message();
    ASSERT_EQ(two->reflectors.size(), 2u);
    EXPECT_EQ(two->reflectors[1].id, 7);
    EXPECT_DOUBLE_EQ(two->reflectors[1].position.x(), 4.0);
    const std::string one = WriteText(dir.File("one.yaml"), "# reflo-map 1\nreflectors:\n  - {id: 1, x: 1.0, y: 2.0}\n");
    EXPECT_FALSE(ReadMap(one, 2).ok());
  }
}

TEST(ImkMap, MalformedNamesLine) {
  TempDir dir;
  const std::string base = "1 0 0 1 0 80 0\n2 1000 0 1 0 80 0\n3 0 1000 1 0 80 0\n";
  for (const char* row : {"4 1 2 1 0", "4 1 2 x 0 80 0", "4 1 2 1 0 -80 0", "4 1 2 1 0 0 0", "2 5 5 1 0 80 0",
                          "4 1 nan 1 0 80 0"}) {
    const std::string path = WriteText(dir.File("bad.imk"), base + row + "\n");
    EXPECT_TRUE(IsInputError(ReadMap(path).status(), path, 4)) << row;
  }
  EXPECT_EQ(WriteMap(dir.File("out.imk"), SampleMap()).code(), StatusCode::kInvalidInput);
}

TEST(WriteMap, RefusesBadMapsAndLeavesNoFile) {
  TempDir dir;
  ReflectorMap dup = SampleMap();
  dup.reflectors[1].id = 1;
  EXPECT_EQ(WriteMap(dir.File("dup.yaml"), dup).code(), StatusCode::kInvalidInput);
  ReflectorMap small = SampleMap();
  small.reflectors.resize(2);
  EXPECT_EQ(WriteMap(dir.File("small.txt"), small).code(), StatusCode::kInvalidInput);
  EXPECT_EQ(WriteMap(dir.File("map.json"), SampleMap()).code(), StatusCode::kInvalidInput);
  EXPECT_TRUE(dir.Files().empty());
}

}  // namespace
}  // namespace reflo
