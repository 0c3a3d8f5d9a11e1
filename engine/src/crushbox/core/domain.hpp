// The simulation domain: per axis either open or periodic. A periodic box may deform
// about its centre at constant volume (pure shear, as LAMMPS `fix deform x erate -r
// y volume remap v`): L_c(t) = L_c0·(1 − rate·t) on the compressed axis, the extended
// axis keeps L_c·L_e·L_f constant, the third axis is fixed.
#pragma once
#include <array>
#include <cmath>

#include "crushbox/types.hpp"

namespace crushbox {

struct PureShear {
  bool on = false;
  int compress_axis = 0;  // L shrinks at `rate`
  int extend_axis = 1;    // L grows to keep the volume
  double rate = 0.0;      // engineering strain rate of the compressed axis [1/s]
};

struct Domain {
  std::array<bool, 3> periodic{false, false, false};
  Vec3 lo0 = Vec3::Zero(), hi0 = Vec3::Zero();  // box at t = 0 [m] (periodic axes)
  PureShear shear;

  // Box lengths at time t [m].
  Vec3 length(double t) const {
    Vec3 l = hi0 - lo0;
    if (shear.on) {
      const double l0c = l[shear.compress_axis];
      const double lc = l0c * (1.0 - shear.rate * t);
      l[shear.extend_axis] = l[shear.extend_axis] * l0c / lc;
      l[shear.compress_axis] = lc;
    }
    return l;
  }
  // dL/dt at time t [m/s].
  Vec3 length_rate(double t) const {
    Vec3 r = Vec3::Zero();
    if (shear.on) {
      const Vec3 l0 = hi0 - lo0;
      const double l0c = l0[shear.compress_axis];
      const double s = 1.0 - shear.rate * t;
      r[shear.compress_axis] = -l0c * shear.rate;
      r[shear.extend_axis] = l0[shear.extend_axis] * shear.rate / (s * s);
    }
    return r;
  }
  Vec3 centre() const { return 0.5 * (lo0 + hi0); }
  Vec3 lo(double t) const { return centre() - 0.5 * length(t); }
  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
};

}  // namespace crushbox
