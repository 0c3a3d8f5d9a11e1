// Small helpers shared by the verification tests (header only, no engine changes).
#pragma once
#include <cmath>
#include <cstdio>
#include <limits>
#include <omp.h>
#include <random>
#include <vector>

#include "crushbox/core/simulation.hpp"

namespace crushbox::testing {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

inline double sphere_mass(double r, double rho) { return rho * sphere_volume(r); }

// An infinite plane through `point` with unit normal `normal` (pointing into the space
// where the particles live).
inline Wall plane(const Vec3& point, const Vec3& normal, double friction = 0.0,
                  double rolling_friction = 0.0) {
  Wall w = make_wall("plane", point, normal, Vec3::UnitX(), kInf, kInf);
  w.friction = friction;
  w.rolling_friction = rolling_friction;
  return w;
}

// One step that keeps per-contact records for contacts().
inline void step_recording(Simulation& s) {
  s.record_next_step();
  s.step();
}

// Accessors by id: the engine re-sorts particles at every neighbour rebuild.
inline std::int64_t idx(const Simulation& s, ParticleId id) { return s.particles.index_of(id); }
inline const Vec3& pos(const Simulation& s, ParticleId id) { return s.particles.x[idx(s, id)]; }
inline const Vec3& vel(const Simulation& s, ParticleId id) { return s.particles.v[idx(s, id)]; }
inline const Vec3& spin(const Simulation& s, ParticleId id) { return s.particles.w[idx(s, id)]; }

// Single- or few-particle tests run on one thread: the OpenMP fork/join of the engine's
// parallel loops costs more than the work (results do not depend on it; see
// test_determinism).
inline void one_thread() { omp_set_num_threads(1); }

// Prints a measured value against its expectation, for the verification record.
inline void report(const char* what, double measured, double expected) {
  const double rel = expected != 0.0 ? measured / expected - 1.0 : measured;
  std::printf("[measured] %-48s measured % .10e expected % .10e rel.err % .3e\n", what, measured,
              expected, rel);
}

// Least-squares slope of y(t).
inline double fit_slope(const std::vector<double>& t, const std::vector<double>& y) {
  const double n = static_cast<double>(t.size());
  double st = 0, sy = 0, stt = 0, sty = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    st += t[k]; sy += y[k]; stt += t[k] * t[k]; sty += t[k] * y[k];
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

}  // namespace crushbox::testing
