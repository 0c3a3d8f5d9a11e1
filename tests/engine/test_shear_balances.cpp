// The balances the apparatus computes for the result's /crushing group (docs/shear.md) and
// the one inertial-number formula I = (v/h)·d·√(ρ/σ) they share with the series.
#include <gtest/gtest.h>

#include <cmath>

#include "crushbox/io/shear_config.hpp"
#include "crushbox/shear/apparatus.hpp"

using namespace crushbox;

namespace {

shear::Apparatus apparatus() {
  const LoadedShearConfig l =
      parse_shear_config("axial_stress_kPa: 150\nshear: {velocity_mm_s: 12.5}\n", "run.yaml");
  shear::Apparatus a(l.cfg);
  a.build_walls(0.03);  // platen at 30 mm
  return a;
}

ParticleInit sphere(double x, double r, double mass_scale) {
  ParticleInit p;
  p.position = Vec3(x, 0.0, 0.01);
  p.radius = r;
  p.mass_scale = mass_scale;
  return p;
}

}  // namespace

// I = (v/h)·d·√(ρ/σ): 12.5 mm/s over 20 mm, 5 mm spheres of 2650 kg/m³ under 150 kPa.
TEST(ShearBalances, InertialNumberIsShearRateTimesDiameterTimesRootOfDensityOverStress) {
  const double v = 0.0125, h = 0.02, d = 0.005, rho = 2650.0, sigma = 150e3;
  EXPECT_NEAR(shear::inertial_number(v, h, d, rho, sigma), 0.625 * 0.005 * std::sqrt(2650.0 / 150e3), 1e-18);
  EXPECT_DOUBLE_EQ(shear::inertial_number(2 * v, h, d, rho, sigma), 2 * shear::inertial_number(v, h, d, rho, sigma));
  EXPECT_DOUBLE_EQ(shear::inertial_number(v, h, d, 4 * rho, sigma), 2 * shear::inertial_number(v, h, d, rho, sigma));
  EXPECT_DOUBLE_EQ(shear::inertial_number(v, h, d, rho, 4 * sigma), 0.5 * shear::inertial_number(v, h, d, rho, sigma));
}

// Sums and maxima over the crush events, masses and volumes now, and the smallest particle
// (the first of the smallest in storage order) with its inertial density ρ·s.
TEST(ShearBalances, SumOverEventsAndSmallestParticle) {
  shear::Apparatus a = apparatus();
  Particles& P = a.sim.particles;
  P.add(sphere(0.000, 0.0025, 1.0));
  P.add(sphere(0.006, 0.0010, 16.0));  // the smallest, first of two
  P.add(sphere(0.012, 0.0010, 4.0));
  a.shear_start_mass = 1.0;
  a.shear_start_volume = 2.0;
  a.wall_work = 3.0;
  a.damping_work = -1.5;
  CrushEvent e1, e2;
  e1.growth_work = 0.25; e1.ke_injected = 0.5; e1.ke_birth = 1.0; e1.ke_parent = 1.5; e1.max_overlap_ratio = 0.02;
  e2.growth_work = 0.5; e2.ke_injected = 0.125; e2.ke_birth = 2.0; e2.ke_parent = 2.25; e2.max_overlap_ratio = 0.01;
  a.fragmentation.events = {e1, e2};

  const shear::Balances b = a.balances();
  EXPECT_EQ(b.events, 2);
  EXPECT_EQ(b.growing_children, 0);
  EXPECT_EQ(b.mass_initial, 1.0);
  EXPECT_EQ(b.volume_initial, 2.0);
  EXPECT_DOUBLE_EQ(b.mass_final, a.total_mass());
  EXPECT_DOUBLE_EQ(b.volume_final, a.solid_volume());
  EXPECT_EQ(b.missing_volume, 0.0);
  EXPECT_EQ(b.wall_work, 3.0);
  EXPECT_EQ(b.damping_work, -1.5);
  EXPECT_DOUBLE_EQ(b.growth_work_total, 0.75);
  EXPECT_DOUBLE_EQ(b.kinetic_energy_injected_total, 0.625);
  EXPECT_DOUBLE_EQ(b.kinetic_energy_injected_max, 0.5);
  EXPECT_DOUBLE_EQ(b.kinetic_energy_change_at_birth_total, -0.75);
  EXPECT_DOUBLE_EQ(b.max_overlap_ratio, 0.02);
  EXPECT_DOUBLE_EQ(b.smallest_diameter, 0.002);
  EXPECT_EQ(b.smallest_inertial_number, shear::inertial_number(a.cfg.shear_velocity, 0.03, 0.002,
                                                               16.0 * a.cfg.density, a.cfg.axial_stress));
}
