// Basic value types shared by the whole engine.
// Units: SI throughout (m, kg, s, N, N·m, Pa). Conversion from config units (mm, kPa,
// MPa) happens once, when a config is loaded; nothing below io/ sees other units.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace crushbox {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Stable particle id: assigned once, never reused (fragments get fresh ids).
using ParticleId = std::int64_t;

// Symmetric 3x3 tensor stored as its 6 independent components (Voigt order
// xx, yy, zz, yz, xz, xy). Used for the particle average stress, which is
// symmetrised at accumulation: sym(a ⊗ b) = (a_i b_j + a_j b_i) / 2.
struct Sym3 {
  double xx = 0, yy = 0, zz = 0, yz = 0, xz = 0, xy = 0;

  // Adds s · sym(a ⊗ b).
  void add_sym_outer(const Vec3& a, const Vec3& b, double s) {
    xx += s * a.x() * b.x();
    yy += s * a.y() * b.y();
    zz += s * a.z() * b.z();
    yz += s * 0.5 * (a.y() * b.z() + a.z() * b.y());
    xz += s * 0.5 * (a.x() * b.z() + a.z() * b.x());
    xy += s * 0.5 * (a.x() * b.y() + a.y() * b.x());
  }
  Sym3& operator*=(double s) {
    xx *= s; yy *= s; zz *= s; yz *= s; xz *= s; xy *= s;
    return *this;
  }
  Mat3 matrix() const {
    Mat3 m;
    m << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return m;
  }
};

}  // namespace crushbox
