#include "reflo/config/localizer_config.h"

#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace reflo {
namespace {

TEST(LocalizerConfigTest, OverridesNestedKeys) {
  auto o = ParseLocalizerConfig(
      "# reflo-config 1\n"
      "extraction: {min_intensity: 1600, centre_method: gaussian}\n"
      "matching:\n"
      "  method: paper_weight\n"
      "  gate_sigma: 4.5\n"
      "motion: {deskew: off, history: 5}\n"
      "solve: {method: svd}\n"
      "status: {max_consecutive_failures: 3}\n",
      "test.yaml");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->extraction.min_intensity, 1600);
  EXPECT_EQ(o->extraction.centre_method, CentreMethod::kGaussian);
  EXPECT_EQ(o->matching.method, AssociationMethod::kPaperWeight);
  EXPECT_EQ(o->matching.gate_sigma, 4.5);
  EXPECT_EQ(o->motion.deskew, DeskewMode::kOff);
  EXPECT_EQ(o->motion.history, 5);
  EXPECT_EQ(o->solve.method, SolveMethod::kSvd);
  EXPECT_EQ(o->status.max_consecutive_failures, 3);
  // Untouched keys keep the defaults.
  EXPECT_EQ(o->init.min_reflectors, LocalizerOptions().init.min_reflectors);
}

TEST(LocalizerConfigTest, EmptyFileGivesDefaults) {
  auto o = ParseLocalizerConfig("", "empty.yaml");
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->matching.gate_sigma, LocalizerOptions().matching.gate_sigma);
}

void ExpectError(const std::string& yaml, const std::string& fragment) {
  auto o = ParseLocalizerConfig(yaml, "bad.yaml");
  ASSERT_FALSE(o.ok()) << yaml;
  EXPECT_EQ(o.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(o.status().message().find(fragment), std::string::npos) << o.status().message();
  EXPECT_EQ(o.status().message().rfind("bad.yaml", 0), 0u) << o.status().message();
}

TEST(LocalizerConfigTest, MalformedInputNamesFileLineAndKey) {
  ExpectError("extraction:\n  min_intensty: 5\n", "bad.yaml:2: unknown key 'extraction.min_intensty'");
  ExpectError("extractor: {min_intensity: 5}\n", "bad.yaml:1: unknown section 'extractor'");
  ExpectError("matching:\n  gate_sigma: wide\n", "bad.yaml:2: key 'matching.gate_sigma': expected a number");
  ExpectError("matching: {min_matched: 2.5}\n", "key 'matching.min_matched': expected an integer");
  ExpectError("matching: {method: hungarian}\n", "expected one of");
  ExpectError("matching: {gate_sigma: [1, 2]}\n", "expected a single value");
  ExpectError("matching: 5\n", "section 'matching' must be a mapping");
  ExpectError("- a\n- b\n", "expected a mapping of sections");
  ExpectError("matching: {gate_sigma: nan}\n", "finite");
  ExpectError("matching: {gate_sigma: .nan}\n", "expected a number");
  ExpectError("matching: {gate_sigma: 3\n", "not valid YAML");
  ExpectError("\n\nstatus:\n  good_rms: 0.001\n", "bad.yaml:4: key 'status.good_rms'");  // fails Validate()
  ExpectError("matching: {iterations: 99999999999}\n", "expected an integer");
  // A window of 1-2 scans cannot measure a twist; more than 8 has no room.
  ExpectError("tracking: {window_scans: 2}\n", "key 'tracking.window_scans'");
  ExpectError("tracking: {window_scans: 9}\n", "key 'tracking.window_scans'");
}

TEST(LocalizerConfigTest, WindowScansZeroTurnsTheWindowOff) {
  auto o = ParseLocalizerConfig("tracking: {window_scans: 0}\n", "off.yaml");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->tracking.window_scans, 0);
  EXPECT_EQ(LocalizerOptions().tracking.window_scans, 6);
}

TEST(LocalizerConfigTest, DumpReadsBackToTheSameOptions) {
  LocalizerOptions o;
  o.matching.gate_sigma = 2.25;
  o.extraction.centre_method = CentreMethod::kGaussian;
  o.motion.prediction = PredictionSource::kPoseHistory;
  const std::string text = DumpLocalizerConfig(o);
  auto back = ParseLocalizerConfig(text, "dump.yaml");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(DumpLocalizerConfig(*back), text);
  EXPECT_EQ(back->matching.gate_sigma, 2.25);
}

TEST(LocalizerConfigTest, MissingFileIsNotFound) {
  auto o = LoadLocalizerConfig("/nonexistent/reflo.yaml");
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.status().code(), StatusCode::kNotFound);
  const std::string path = ::testing::TempDir() + "/reflo_config_test.yaml";
  std::ofstream(path) << "init: {verify_gate: 0.2}\n";
  auto ok = LoadLocalizerConfig(path);
  ASSERT_TRUE(ok.ok()) << ok.status().message();
  EXPECT_EQ(ok->init.verify_gate, 0.2);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace reflo
