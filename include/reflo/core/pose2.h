// SE(2) poses with frame-explicit naming: T_a_b maps points in frame b to
// frame a, so T_map_lidar = T_map_vehicle * T_vehicle_lidar.
// All angles are normalised to (-pi, pi] by NormalizeAngle and nowhere else.
#ifndef REFLO_CORE_POSE2_H_
#define REFLO_CORE_POSE2_H_

#include <cmath>

#include <Eigen/Core>

namespace reflo {

constexpr double kPi = 3.14159265358979323846;

// Normalises to (-pi, pi]. The single place where angles are wrapped.
inline double NormalizeAngle(double a) {
  if (!std::isfinite(a)) return a;
  a = std::fmod(a, 2.0 * kPi);  // (-2pi, 2pi)
  if (a <= -kPi) a += 2.0 * kPi;
  if (a > kPi) a -= 2.0 * kPi;
  return a;
}

inline double DegToRad(double d) { return d * kPi / 180.0; }
inline double RadToDeg(double r) { return r * 180.0 / kPi; }

struct Pose2 {
  double x = 0.0;      // m
  double y = 0.0;      // m
  double theta = 0.0;  // rad, (-pi, pi]

  Pose2() = default;
  Pose2(double x_in, double y_in, double theta_in) : x(x_in), y(y_in), theta(NormalizeAngle(theta_in)) {}

  Eigen::Vector2d translation() const { return {x, y}; }
  Eigen::Matrix2d rotation() const {
    const double c = std::cos(theta), s = std::sin(theta);
    Eigen::Matrix2d r;
    r << c, -s, s, c;
    return r;
  }
  // this * p: a point of the child frame expressed in the parent frame.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return {x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y()};
  }
  Pose2 operator*(const Pose2& o) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return Pose2(x + c * o.x - s * o.y, y + s * o.x + c * o.y, theta + o.theta);
  }
  Pose2 inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return Pose2(-c * x - s * y, s * x - c * y, -theta);
  }
  bool allFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta); }
};

}  // namespace reflo

#endif  // REFLO_CORE_POSE2_H_
