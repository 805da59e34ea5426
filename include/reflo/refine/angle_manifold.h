// The yaw of a 2D pose as a Ceres 2.1 Manifold (the Manifold API only; no
// LocalParameterization). Plus wraps x + delta to (-pi, pi]; unlike the Ceres
// pose_graph_2d example, Minus wraps the difference too, so that
// Minus(Plus(x, d), x) == d near +-pi (refinement-notes.md section 2).
#ifndef REFLO_REFINE_ANGLE_MANIFOLD_H_
#define REFLO_REFINE_ANGLE_MANIFOLD_H_

#include <ceres/manifold.h>
#include <ceres/product_manifold.h>

#include "reflo/core/pose2.h"

namespace reflo::refine {

class AngleManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 1; }
  int TangentSize() const override { return 1; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override {
    *x_plus_delta = NormalizeAngle(*x + *delta);
    return true;
  }
  bool PlusJacobian(const double* /*x*/, double* jacobian) const override {
    *jacobian = 1.0;
    return true;
  }
  bool Minus(const double* y, const double* x, double* y_minus_x) const override {
    *y_minus_x = NormalizeAngle(*y - *x);
    return true;
  }
  bool MinusJacobian(const double* /*x*/, double* jacobian) const override {
    *jacobian = 1.0;
    return true;
  }
};

// A vehicle pose block [x, y, theta]: Euclidean translation, wrapped yaw.
using Pose2Manifold = ceres::ProductManifold<ceres::EuclideanManifold<2>, AngleManifold>;

}  // namespace reflo::refine

#endif  // REFLO_REFINE_ANGLE_MANIFOLD_H_
