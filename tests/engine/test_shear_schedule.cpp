// The shear stage's schedule (docs/shear.md, "Stages"): the smooth start ramps the upper
// box's velocity over shear.ramp_mm, and series, snapshots and the end of the run are keyed
// to the displacement this schedule imposes.
#include <gtest/gtest.h>

#include <cmath>

#include "crushbox/io/shear_config.hpp"
#include "crushbox/shear/apparatus.hpp"

using namespace crushbox;

namespace {

shear::Apparatus schedule(const std::string& shear_keys, double dt) {
  const LoadedShearConfig l = parse_shear_config("shear: {" + shear_keys + "}\n", "run.yaml");
  shear::Apparatus a(l.cfg);
  a.sim.params.dt = dt;
  return a;
}

}  // namespace

// Summing v(j)·dt step by step gives the closed form; the ramp imposes ramp_mm and ends at
// the full velocity with zero acceleration at both ends; the run ends at displacement_mm.
TEST(ShearSchedule, RampImposesItsDisplacementAndTheRunEndsAtTheTarget) {
  const double dt = 7.5e-8;  // [s]
  for (const char* keys : {"velocity_mm_s: 50, displacement_mm: 2.0, ramp_mm: 0.5",
                           "velocity_mm_s: 1000, displacement_mm: 17.6, ramp_mm: 0.25",
                           "velocity_mm_s: 12.5, displacement_mm: 1.0, ramp_mm: 0"}) {
    SCOPED_TRACE(keys);
    const shear::Apparatus a = schedule(keys, dt);
    const double v = a.cfg.shear_velocity, step = v * dt;
    const std::int64_t n = a.shear_ramp_steps(), total = a.shear_steps_total();
    double u = 0.0, vmax_jump = 0.0, v_prev = 0.0;
    for (std::int64_t j = 1; j <= total; ++j) {
      const double vj = a.shear_velocity_at(j);
      ASSERT_GE(vj, v_prev);  // never decelerates
      vmax_jump = std::max(vmax_jump, vj - v_prev);
      v_prev = vj;
      u += vj * dt;
      // the running sum's rounding: at most j·ε·u, j ≤ 3e5 here
      if (j % 997 == 0 || j == n || j == total) {
        ASSERT_NEAR(a.shear_displacement_after(j), u, 1e-10 * u);
      }
    }
    EXPECT_NEAR(a.shear_displacement_after(n), a.cfg.shear_ramp, step);
    EXPECT_NEAR(u, a.cfg.shear_displacement, step);
    EXPECT_DOUBLE_EQ(a.shear_velocity_at(n + 1), v);
    if (n > 0) {
      // smoothstep: the largest change of velocity per step is 1.5·v/n (at mid-ramp), and
      // the first and last steps of the ramp change it by O(v/n²)
      EXPECT_LE(vmax_jump, 1.5 * v / static_cast<double>(n) * (1.0 + 1e-9));
      EXPECT_LT(a.shear_velocity_at(1), 10.0 * v / (static_cast<double>(n) * static_cast<double>(n)));
      EXPECT_LT(v - a.shear_velocity_at(n), 10.0 * v / (static_cast<double>(n) * static_cast<double>(n)));
    } else {
      EXPECT_DOUBLE_EQ(a.shear_velocity_at(1), v);  // ramp 0: the impulsive start of before
    }
  }
}

// Outputs keyed to displacement land on the step whose nominal displacement is nearest,
// inside the ramp (steps unequal in u) and after it; series rows are strictly increasing.
TEST(ShearSchedule, OutputsLandOnTheNearestStepInAndAfterTheRamp) {
  const shear::Apparatus a = schedule("velocity_mm_s: 50, displacement_mm: 2.0, ramp_mm: 0.5", 7.5e-8);
  const double step = a.cfg.shear_velocity * a.sim.params.dt;
  for (double u : {1e-6, 0.02e-3, 0.1e-3, 0.3e-3, 0.4999e-3, 0.5e-3, 0.77e-3, 2.0e-3}) {
    const std::int64_t j = a.shear_step_at(u);
    const double e = std::abs(a.shear_displacement_after(j) - u);
    EXPECT_LE(e, std::abs(a.shear_displacement_after(j - 1) - u)) << u;
    EXPECT_LE(e, std::abs(a.shear_displacement_after(j + 1) - u)) << u;
    EXPECT_LE(e, step) << u;
  }
  const auto rows = a.shear_series_steps();
  ASSERT_FALSE(rows.empty());
  for (std::size_t k = 1; k < rows.size(); ++k) EXPECT_GT(rows[k], rows[k - 1]);
  EXPECT_GT(rows.front(), 1);
  EXPECT_LT(rows.back(), a.shear_steps_total());
  // one row per series_every of displacement (default 0.05 mm): 2.0 mm → 39 between the ends
  EXPECT_EQ(rows.size(), 39u);
}
