#include "reflo/io/mount_io.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace reflo {
namespace {

using testing::IsInputError;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

TEST(Mount, RoundTripWithSigmaAndComments) {
  TempDir dir;
  const std::string path = dir.File("mount.yaml");
  Mount m;
  m.T_vehicle_lidar = Pose2(0.5012345, -0.0031, 0.0123456789);
  m.has_sigma = true;
  m.sigma = Eigen::Vector3d(0.001, 0.0012, 0.0002);
  ASSERT_TRUE(WriteMount(path, m, {"y held at its prior: unobservable", "two\nlines"}).ok());
  const std::string text = ReadText(path);
  EXPECT_EQ(text.rfind("# reflo-mount 1\n# y held at its prior: unobservable\n# two lines\n", 0), 0u) << text;
  const auto back = ReadMount(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->T_vehicle_lidar.x, m.T_vehicle_lidar.x);
  EXPECT_EQ(back->T_vehicle_lidar.y, m.T_vehicle_lidar.y);
  EXPECT_EQ(back->T_vehicle_lidar.theta, m.T_vehicle_lidar.theta);
  EXPECT_TRUE(back->has_sigma);
  EXPECT_EQ(back->sigma, m.sigma);
}

TEST(Mount, SigmaIsOptionalOnRead) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("m.yaml"),
                "# reflo-mount 1\nlidar_in_vehicle: {x: 0.500, y: 0.000, yaw: 0.0}     # metres, radians\n");
  const auto m = ReadMount(path);
  ASSERT_TRUE(m.ok()) << m.status().message();
  EXPECT_EQ(m->T_vehicle_lidar.x, 0.5);
  EXPECT_FALSE(m->has_sigma);
  Mount no_sigma;
  ASSERT_TRUE(WriteMount(dir.File("w.yaml"), no_sigma).ok());
  EXPECT_EQ(ReadText(dir.File("w.yaml")).find("sigma"), std::string::npos);
}

TEST(Mount, YawIsNormalized) {
  TempDir dir;
  const std::string path =
      WriteText(dir.File("m.yaml"), "# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0, yaw: 6.5}\n");
  const auto m = ReadMount(path);
  ASSERT_TRUE(m.ok());
  EXPECT_NEAR(m->T_vehicle_lidar.theta, 6.5 - 2 * kPi, 1e-12);
}

TEST(Mount, MalformedNamesFileAndLine) {
  TempDir dir;
  struct Case {
    const char* text;
    long line;
  };
  const Case cases[] = {
      {"lidar_in_vehicle: {x: 0, y: 0, yaw: 0}\n", 1},
      {"# reflo-mount 2\nlidar_in_vehicle: {x: 0, y: 0, yaw: 0}\n", 1},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0, yaw: 0}\nextra: 1\n", 3},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0, yaw: 0, z: 1}\n", 2},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0}\n", 2},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0.5m, y: 0, yaw: 0}\n", 2},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: .nan, y: 0, yaw: 0}\n", 2},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0, yaw: 0}\nsigma: {x: -1, y: 0, yaw: 0}\n", 3},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0, yaw: 0}\nsigma: {x: 1, y: 0}\n", 3},
      {"# reflo-mount 1\nlidar_in_vehicle: [0, 0, 0]\n", 2},
      {"# reflo-mount 1\nlidar_in_vehicle: {x: 0, y: 0, yaw: 0\n", 3},
      {"# reflo-mount 1\nsigma: {x: 1, y: 0, yaw: 0}\n", 0},
  };
  for (const Case& c : cases) {
    const std::string path = WriteText(dir.File("bad.yaml"), c.text);
    const auto m = ReadMount(path);
    EXPECT_TRUE(IsInputError(m.status(), path, c.line)) << c.text;
  }
  EXPECT_EQ(ReadMount(dir.File("missing.yaml")).status().code(), StatusCode::kNotFound);
  EXPECT_TRUE(IsInputError(ReadMount(dir.path()).status(), dir.path(), 0));
  const std::string empty = WriteText(dir.File("empty.yaml"), "");
  EXPECT_TRUE(IsInputError(ReadMount(empty).status(), empty, 0));
}

}  // namespace
}  // namespace reflo
