#include "reflo/sim/ray_caster.h"

#include <cmath>

#include <gtest/gtest.h>

#include "reflo/sim/rng.h"

namespace reflo::sim {
namespace {

Reflector MakeReflector(int id, double x, double y, double r = 0.04) {
  Reflector ref;
  ref.id = id;
  ref.position = Eigen::Vector2d(x, y);
  ref.radius = r;
  return ref;
}

TEST(RayCasterTest, RayThroughCylinderCentreReturnsDistanceMinusRadius) {
  EXPECT_NEAR(RayCircle({0, 0}, {1, 0}, {5, 0}, 0.04), 4.96, 1e-12);
  const Eigen::Vector2d dir = Eigen::Vector2d(3, 4).normalized();
  EXPECT_NEAR(RayCircle({1, 1}, dir, Eigen::Vector2d(1, 1) + 10.0 * dir, 0.05), 9.95, 1e-12);
}

TEST(RayCasterTest, CircleMissesAndBehind) {
  EXPECT_LT(RayCircle({0, 0}, {1, 0}, {5, 0.05}, 0.04), 0.0);  // passes 1 cm beside
  EXPECT_LT(RayCircle({0, 0}, {-1, 0}, {5, 0}, 0.04), 0.0);    // behind
  // Grazing at exactly the tangent still touches.
  EXPECT_NEAR(RayCircle({0, 0}, {1, 0}, {5, 0.04}, 0.04), 5.0, 1e-9);
}

TEST(RayCasterTest, SegmentHitMissAndParallel) {
  EXPECT_NEAR(RaySegment({0, 0}, {1, 0}, {3, -1}, {3, 1}), 3.0, 1e-12);
  EXPECT_LT(RaySegment({0, 0}, {1, 0}, {3, 0.5}, {3, 1}), 0.0);
  EXPECT_LT(RaySegment({0, 0}, {1, 0}, {-3, -1}, {-3, 1}), 0.0);
  EXPECT_LT(RaySegment({0, 0}, {1, 0}, {1, 0}, {4, 0}), 0.0);  // collinear: no return
  const Eigen::Vector2d d = Eigen::Vector2d(1, 1).normalized();
  EXPECT_NEAR(RaySegment({0, 0}, d, {2, 0}, {2, 5}), 2.0 * std::sqrt(2.0), 1e-12);
}

TEST(RayCasterTest, NearestHitOccludes) {
  World w;
  w.reflectors.push_back(MakeReflector(1, 6.0, 0.0));
  Pillar p;
  p.center = Eigen::Vector2d(3.0, 0.0);
  p.radius = 0.2;
  w.pillars.push_back(p);
  Segment wall;
  wall.a = Eigen::Vector2d(10, -5);
  wall.b = Eigen::Vector2d(10, 5);
  w.walls.push_back(wall);
  ScannerModel m;
  RayCaster caster(&w, &m);
  caster.PrepareAll();
  RayHit h = caster.Cast({0, 0}, {1, 0});
  EXPECT_EQ(h.kind, HitKind::kPillar);
  EXPECT_NEAR(h.range, 2.8, 1e-12);
  // Slightly above the pillar the reflector is hidden too; higher still the wall.
  h = caster.Cast({0, 0}, Eigen::Vector2d(10, 1).normalized());
  EXPECT_EQ(h.kind, HitKind::kWall);
  EXPECT_NEAR(h.range, std::sqrt(101.0), 1e-9);
  w.pillars.clear();
  caster.PrepareAll();
  h = caster.Cast({0, 0}, {1, 0});
  EXPECT_EQ(h.kind, HitKind::kReflector);
  EXPECT_NEAR(h.range, 5.96, 1e-12);
  // Skipping the reflector (used for mixed pixels) reveals the wall behind it.
  EXPECT_EQ(caster.Cast({0, 0}, {1, 0}, 0).kind, HitKind::kWall);
}

// The per-revolution cull must never drop a hit: compare with no cull for
// random rays from within the sweep disc.
TEST(RayCasterTest, CullGivesTheSameHitsAsNoCull) {
  World w;
  Rng rng(7);
  for (int i = 0; i < 60; ++i) w.reflectors.push_back(MakeReflector(i, rng.Uniform(-25, 25), rng.Uniform(-25, 25)));
  for (int i = 0; i < 30; ++i) {
    Segment s;
    s.a = Eigen::Vector2d(rng.Uniform(-40, 40), rng.Uniform(-40, 40));
    s.b = s.a + Eigen::Vector2d(rng.Uniform(-8, 8), rng.Uniform(-8, 8));
    w.walls.push_back(s);
  }
  for (int i = 0; i < 10; ++i) {
    Pillar p;
    p.center = Eigen::Vector2d(rng.Uniform(-30, 30), rng.Uniform(-30, 30));
    p.radius = 0.3;
    w.pillars.push_back(p);
  }
  ScannerModel m;
  m.max_range = 20.0;
  RayCaster culled(&w, &m), all(&w, &m);
  all.PrepareAll();
  const Eigen::Vector2d center(1.0, -2.0);
  const double sweep = 0.3;
  culled.Prepare(center, sweep);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const double a = rng.Uniform(-kPi, kPi), rr = sweep * std::sqrt(rng.Uniform());
    const Eigen::Vector2d o = center + rr * Eigen::Vector2d(std::cos(a), std::sin(a));
    const double phi = rng.Uniform(-kPi, kPi);
    const Eigen::Vector2d d(std::cos(phi), std::sin(phi));
    const RayHit h1 = all.Cast(o, d), h2 = culled.Cast(o, d);
    if (h1.kind == HitKind::kNone || h1.range > m.max_range) continue;
    ++hits;
    ASSERT_EQ(h1.kind, h2.kind) << i;
    ASSERT_EQ(h1.index, h2.index) << i;
    ASSERT_DOUBLE_EQ(h1.range, h2.range) << i;
  }
  EXPECT_GT(hits, 5000);
}

TEST(RayCasterTest, IntensityLaws) {
  World w;
  w.reflectors.push_back(MakeReflector(1, 5.0, 0.0));
  Segment wall;
  wall.a = Eigen::Vector2d(5, -5);
  wall.b = Eigen::Vector2d(5, 5);
  w.walls.push_back(wall);
  Segment strip = wall, metal = wall;
  strip.kind = SurfaceKind::kRetroStrip;
  metal.kind = SurfaceKind::kShinyMetal;
  w.spurious = {strip, metal};
  ScannerModel m;
  auto at = [&](HitKind kind, int index, double range, double c) {
    RayHit h;
    h.kind = kind;
    h.index = index;
    h.range = range;
    h.cos_incidence = c;
    return HitIntensity(m, w, h);
  };
  // Reflector: peaks at the centre (normal incidence), falls towards the
  // edges and with distance, always far above a diffuse wall.
  EXPECT_GT(at(HitKind::kReflector, 0, 5, 1.0), at(HitKind::kReflector, 0, 5, 0.5));
  EXPECT_GT(at(HitKind::kReflector, 0, 5, 1.0), at(HitKind::kReflector, 0, 20, 1.0));
  EXPECT_GT(at(HitKind::kReflector, 0, 30, 1.0), 1500.0);
  EXPECT_LE(at(HitKind::kReflector, 0, 0.5, 1.0), 4095.0);
  EXPECT_LE(at(HitKind::kWall, 0, 1.0, 1.0), 600.0);
  EXPECT_GE(at(HitKind::kWall, 0, 29.0, 0.05), 32.0);
  // Strip: flatter than a cylinder (still bright at 60 deg incidence).
  EXPECT_GT(at(HitKind::kSpurious, 0, 5, 0.5) / at(HitKind::kSpurious, 0, 5, 1.0), 0.75);
  // Metal: bright at normal incidence only.
  EXPECT_GT(at(HitKind::kSpurious, 1, 5, 1.0), 2500.0);
  EXPECT_LT(at(HitKind::kSpurious, 1, 5, std::cos(0.3)), 600.0);
}

}  // namespace
}  // namespace reflo::sim
