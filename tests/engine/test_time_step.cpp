// Time-step stability (central difference / leapfrog). For an undamped linear oscillator
// of angular frequency ω the scheme is stable exactly when ω·dt < 2. The engine's
// estimate, critical_time_step = min(√(m/k), √(I/k_rot)), is 1/ω of a single spring, so any
// safety factor <= 1 stays inside the bound even for a particle with several springs
// (ω_eff·dt = safety·√(k_eff/k) < 2 for up to 4 springs at safety 1, up to 100 at 0.2).
#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

constexpr double kR = 2.5e-3;  // [m]

// A sphere squeezed between two frictionless walls (two normal springs in series with
// its mass: ω = √(2kn/m)); returns the largest |z − z0| over the run [m].
double squeezed_amplitude(double dt_over_limit, int steps) {
  Simulation s;
  const double delta = 1e-4;  // initial overlap on each side [m]: linear while |z − z0| < δ
  const double h = 2 * (kR - delta);
  s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  s.walls.push_back(plane(Vec3(0, 0, h), -Vec3::UnitZ()));
  ParticleInit p;
  p.radius = kR;
  p.position = Vec3(0, 0, h / 2 + 1e-8);  // off-centre by 1e-8 m: it oscillates
  const ParticleId id = s.particles.add(p);
  const double m = s.particles.m[0];
  const double omega = std::sqrt(2 * s.params.contact.kn / m);
  s.params.dt = dt_over_limit * 2.0 / omega;
  s.init();
  double amp = 0.0;
  for (int k = 0; k < steps; ++k) {
    s.step();
    amp = std::max(amp, std::abs(s.particles.x[s.particles.index_of(id)].z() - h / 2));
  }
  return amp;
}

}  // namespace

// Below the bound (ω·dt = 1.9) the amplitude stays bounded (it is 1e-8 m initially; the
// scheme's modified energy keeps it within a factor 1/√(1 − (ω dt/2)²) ≈ 3.2); above it
// (ω·dt = 2.1) it grows by |λ| ≈ 1.9 per step until it leaves the linear regime (> δ).
TEST(TimeStep, LeapfrogStableExactlyBelowOmegaDtTwo) {
  one_thread();
  EXPECT_LT(squeezed_amplitude(0.95, 2000), 4e-8);
  EXPECT_GT(squeezed_amplitude(1.05, 2000), 1e-4);
}

// The estimate itself: translational √(m/kn) against rotational √(I/(ks·R² + ks·R²))
// (shear spring lever arm plus rolling spring at a wall, R̄ = R), relative 1e-15.
TEST(TimeStep, CriticalStepIsTheSmallerOfTranslationAndRotation) {
  ContactParams p;
  p.kn = 5.5e8;
  p.ks = 5.5e8;
  const double m = 2650 * sphere_volume(kR);
  const double t_trans = std::sqrt(m / p.kn);
  const double t_rot = std::sqrt(0.4 * m * kR * kR / (2 * p.ks * kR * kR));
  EXPECT_NEAR(critical_time_step(p, m, kR), std::min(t_trans, t_rot), 1e-15 * t_rot);
  p.rolling = false;
  p.ks = 1e6;  // soft shear spring, no rolling: translation limits
  EXPECT_NEAR(critical_time_step(p, m, kR), std::sqrt(m / p.kn), 1e-15 * t_trans);
}

// stable_time_step scales the smallest particle's limit by the safety factor, uses the
// inertial (scaled) mass, and refuses a system with nothing free.
TEST(TimeStep, StableTimeStepUsesSmallestFreeParticleAndScaledMass) {
  Simulation s;
  ParticleInit big, small, fixed;
  big.radius = kR;
  small.radius = 0.5 * kR;
  small.position = Vec3(1, 0, 0);
  small.mass_scale = 4.0;
  fixed.radius = 0.1 * kR;
  fixed.position = Vec3(2, 0, 0);
  fixed.fixed = true;
  s.particles.add(big);
  s.particles.add(small);
  s.particles.add(fixed);
  const double ms = 4.0 * 2650 * sphere_volume(0.5 * kR);
  EXPECT_DOUBLE_EQ(s.stable_time_step(0.2), 0.2 * critical_time_step(s.params.contact, ms, 0.5 * kR));
  Simulation none;
  none.particles.add(fixed);
  EXPECT_THROW(none.stable_time_step(0.2), std::invalid_argument);
}
