#include "common/coordinated_turn.hpp"

#include <cmath>

#include "common/quaternion.hpp"

namespace alight::common {

namespace {
using Vector8d = Eigen::Matrix<double, 8, 1>;
using Matrix8d = Eigen::Matrix<double, 8, 8>;
}  // namespace

Vector8d coordinated_turn(const Vector8d& s, double dt, Matrix8d* F) {
  const double vx = s[4], vy = s[5], w = s[7], wt = w * dt;
  const double sn = std::sin(wt), cs = std::cos(wt);
  // x moves by vx a - vy b and y by vx b + vy a, with a = sin(wt) / w and b = (1 - cos(wt)) / w;
  // da and db are their derivatives in w. Near a straight line, their series (the exact forms
  // divide by w).
  double a, b, da, db;
  if (std::abs(wt) < 1e-4) {
    const double wt2 = wt * wt;
    a = dt * (1 - wt2 / 6);
    b = 0.5 * w * dt * dt * (1 - wt2 / 12);
    da = -w * dt * dt * dt / 3;
    db = 0.5 * dt * dt * (1 - wt2 / 4);
  } else {
    a = sn / w;
    b = (1 - cs) / w;
    da = (wt * cs - sn) / (w * w);
    db = (wt * sn - (1 - cs)) / (w * w);
  }
  Vector8d out = s;
  out[0] += vx * a - vy * b;
  out[1] += vx * b + vy * a;
  out[2] += s[6] * dt;
  out[3] = wrap_angle(s[3] + wt);
  out[4] = vx * cs - vy * sn;
  out[5] = vx * sn + vy * cs;
  if (F) {
    F->setIdentity();
    (*F)(0, 4) = a;
    (*F)(0, 5) = -b;
    (*F)(0, 7) = vx * da - vy * db;
    (*F)(1, 4) = b;
    (*F)(1, 5) = a;
    (*F)(1, 7) = vx * db + vy * da;
    (*F)(2, 6) = dt;
    (*F)(3, 7) = dt;
    (*F)(4, 4) = cs;
    (*F)(4, 5) = -sn;
    (*F)(4, 7) = -dt * (vx * sn + vy * cs);
    (*F)(5, 4) = sn;
    (*F)(5, 5) = cs;
    (*F)(5, 7) = dt * (vx * cs - vy * sn);
  }
  return out;
}

}  // namespace alight::common
