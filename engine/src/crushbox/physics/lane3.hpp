// A plain 3-vector of doubles for the contact law. Eigen's fixed-size Vector3d is used
// everywhere else; inside the pair loop its storage copies stop GCC from vectorising
// across contacts, so the law is written on this trivially copyable type, which offers
// the small subset of Eigen's interface the law needs and converts to and from Vec3.
#pragma once
#include <cmath>
#include <ostream>

#include "crushbox/types.hpp"

namespace crushbox {

struct Lane3 {
  double a[3];
  Lane3() = default;
  constexpr Lane3(double x, double y, double z) : a{x, y, z} {}
  template <class D>
  Lane3(const Eigen::MatrixBase<D>& v) : a{v.x(), v.y(), v.z()} {}  // NOLINT: implicit by design
  operator Vec3() const { return Vec3(a[0], a[1], a[2]); }  // NOLINT
  static constexpr Lane3 Zero() { return Lane3(0.0, 0.0, 0.0); }

  double x() const { return a[0]; }
  double y() const { return a[1]; }
  double z() const { return a[2]; }
  double operator[](int k) const { return a[k]; }
  double dot(const Lane3& b) const { return a[0] * b.a[0] + a[1] * b.a[1] + a[2] * b.a[2]; }
  double squaredNorm() const { return dot(*this); }
  double norm() const { return std::sqrt(squaredNorm()); }
  Lane3 cross(const Lane3& b) const {
    return {a[1] * b.a[2] - a[2] * b.a[1], a[2] * b.a[0] - a[0] * b.a[2], a[0] * b.a[1] - a[1] * b.a[0]};
  }
  Lane3& operator+=(const Lane3& b) { a[0] += b.a[0]; a[1] += b.a[1]; a[2] += b.a[2]; return *this; }
  Lane3& operator-=(const Lane3& b) { a[0] -= b.a[0]; a[1] -= b.a[1]; a[2] -= b.a[2]; return *this; }
  Lane3& operator*=(double s) { a[0] *= s; a[1] *= s; a[2] *= s; return *this; }
  friend Lane3 operator+(Lane3 x, const Lane3& y) { return x += y; }
  friend Lane3 operator-(Lane3 x, const Lane3& y) { return x -= y; }
  friend Lane3 operator-(const Lane3& x) { return {-x.a[0], -x.a[1], -x.a[2]}; }
  friend Lane3 operator*(double s, Lane3 x) { return x *= s; }
  friend Lane3 operator*(Lane3 x, double s) { return x *= s; }
  friend bool operator==(const Lane3& x, const Lane3& y) {
    return x.a[0] == y.a[0] && x.a[1] == y.a[1] && x.a[2] == y.a[2];
  }
  friend std::ostream& operator<<(std::ostream& o, const Lane3& x) {
    return o << '(' << x.a[0] << ", " << x.a[1] << ", " << x.a[2] << ')';
  }
};

}  // namespace crushbox
