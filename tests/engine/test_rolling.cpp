// Rolling resistance (Iwashita–Oda / PFC rrlinear) and the sliding-to-rolling
// transition of a single sphere on a wall under gravity g = 9.81 m/s².
//
// Setup common to all tests: R = 2.5 mm, ρ = 2650 kg/m³, kn = ks = 1e6 N/m (softer than
// the 5.5e8 of docs/spec.md §2.1 so dt = 0.1 × the engine's stable step is ~5.9e-7 s and runs stay
// short; none of the expectations below depends on kn or ks — they only set the elastic
// transients, whose periods are ~10–100 µs), no local damping, no dashpots. The sphere
// starts at its static overlap δ = m·g_n/kn on the plane z = 0 (no bouncing).
// The wall's rolling resistance uses R̄ = R (docs/spec.md §2.1).
//
// Analytic expectations (a/R = 1 − δ/2R ≈ 1 − 3e-7 neglected):
//   rolling on a level wall:   dv/dt = −(5/7)·μr·g
//   incline angle β, rolling:  dv/dt = (5/7)·g·(sin β − μr·cos β)   if tan β > μr
//                              at rest (static)                      if tan β < μr
//   launched sliding (v0, ω0 = 0), μr = 0:  rolling from t = 2v0/(7μg) at speed 5v0/7.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

constexpr double kR = 2.5e-3, kRho = 2650.0, kG = 9.81, kK = 1e6;

struct Ball {
  Simulation s;
  ParticleId id = -1;
  double m = 0;
};

// Sphere on the plane z = 0 with gravity g·(sin β, 0, −cos β) (the incline is made by
// tilting gravity, the wall stays level), initial velocity v0 along x, spin ω0 about y.
void setup(Ball& b, double beta, double mu, double mu_r, double v0, double w0) {
  one_thread();
  Simulation& s = b.s;
  s.params.contact.kn = kK;
  s.params.contact.ks = kK;
  s.params.contact.rolling = true;
  s.params.gravity = kG * Vec3(std::sin(beta), 0.0, -std::cos(beta));
  s.params.local_damping = 0.0;
  s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ(), mu, mu_r));
  b.m = sphere_mass(kR, kRho);
  const double delta = b.m * kG * std::cos(beta) / kK;
  ParticleInit p;
  p.radius = kR;
  p.density = kRho;
  p.position = Vec3(0, 0, kR - delta);
  p.velocity = Vec3(v0, 0, 0);
  p.spin = Vec3(0, w0, 0);
  b.id = s.particles.add(p);
  s.params.dt = s.stable_time_step(0.1);
  s.init();
}

// Lever arm from the centre to the contact point (the engine's R − δ/2).
double arm(double beta, double m) { return kR - 0.5 * m * kG * std::cos(beta) / kK; }

// Runs for `t_end` seconds, sampling v_x in [t0, t_end] for a slope fit.
double fitted_acceleration(Ball& b, double t0, double t_end) {
  std::vector<double> t, v;
  while (b.s.time() < t_end) {
    b.s.step();
    // v is the half-step velocity v(t − dt/2) after the step that reached time t
    if (b.s.time() >= t0) {
      t.push_back(b.s.time() - 0.5 * b.s.params.dt);
      v.push_back(vel(b.s, b.id).x());
    }
  }
  return fit_slope(t, v);
}

}  // namespace

// Level wall, rolling with v0 = 0.1 m/s (stops after 0.14 s). Expectation
// a = −(5/7)·μr·g = −0.7007 m/s² (μr = 0.1, μ = 0.5 so it never slips). Measured by a
// least-squares fit of v_x over t ∈ [0.01, 0.12] s, after the start-up transient of the
// shear spring. Tolerance 1 % (requested); the transient (an undamped ~20 kHz shear
// oscillation of amplitude ~1e-5 m/s) biases the fit by ≪ 1e-3.
TEST(Rolling, LevelWallDeceleration) {
  const double mu_r = 0.1, v0 = 0.1;
  Ball b;
  setup(b, 0.0, 0.5, mu_r, v0, 0.0);
  b.s.particles.w[idx(b.s, b.id)].y() = v0 / arm(0.0, b.m);  // rolling without slip
  const double a = fitted_acceleration(b, 0.01, 0.12);
  const double expect = -5.0 / 7.0 * mu_r * kG;
  EXPECT_NEAR(a, expect, 0.01 * std::abs(expect));
  // still rolling (no slip): contact point at rest to ~1e-4 of the speed
  const Vec3 v = vel(b.s, b.id), w = spin(b.s, b.id);
  EXPECT_NEAR(v.x() - w.y() * arm(0.0, b.m), 0.0, 1e-3 * v0);
  report("level rolling deceleration [m/s^2]", a, expect);
}

// Incline with tan β = 0.8·μr, starting at rest: the rolling moment can hold it
// (required R·m·g·sin β ≤ μr·R·m·g·cos β). Expectation: it stays at rest — bounded
// displacement and velocity. With no damping the elastic springs (shear and rolling)
// keep a small oscillation, so "rest" is checked as: |x − x0| < 1e-6 m (the elastic
// deflection scale is m·g/k ≈ 2e-9 m, and the rolling spring may yield once in the first
// overshoot) and |v| < 1e-4 m/s over 0.1 s, where a free roll at (5/7)·g·sin β would
// have reached 0.056 m/s and 2.8 mm; and no drift: the mean displacement over the last
// half differs from the first half's by < 1e-7 m.
TEST(Rolling, InclineBelowThresholdStaysAtRest) {
  const double mu_r = 0.1, beta = std::atan(0.8 * mu_r);
  Ball b;
  setup(b, beta, 0.5, mu_r, 0.0, 0.0);
  const double x0 = pos(b.s, b.id).x();
  double max_dx = 0, max_v = 0, sum1 = 0, sum2 = 0;
  long n1 = 0, n2 = 0;
  const double t_end = 0.1;
  while (b.s.time() < t_end) {
    b.s.step();
    const double dx = pos(b.s, b.id).x() - x0;
    max_dx = std::max(max_dx, std::abs(dx));
    max_v = std::max(max_v, vel(b.s, b.id).norm());
    if (b.s.time() < 0.5 * t_end) { sum1 += dx; ++n1; } else { sum2 += dx; ++n2; }
  }
  EXPECT_LT(max_dx, 1e-6);
  EXPECT_LT(max_v, 1e-4);
  EXPECT_LT(std::abs(sum2 / n2 - sum1 / n1), 1e-7);
  report("incline 0.8 mu_r: max |x - x0| [m]", max_dx, 0.0);
  report("incline 0.8 mu_r: max |v| [m/s]", max_v, 0.0);
  report("incline 0.8 mu_r: drift of mean x [m]", sum2 / n2 - sum1 / n1, 0.0);
}

// Incline with tan β = 1.5·μr from rest: rolls down with a = (5/7)·g·(sin β − μr cos β).
// Fit over [0.005, 0.05] s; tolerance 1 %.
TEST(Rolling, InclineAboveThresholdAccelerates) {
  const double mu_r = 0.1, beta = std::atan(1.5 * mu_r);
  Ball b;
  setup(b, beta, 0.5, mu_r, 0.0, 0.0);
  const double a = fitted_acceleration(b, 0.005, 0.05);
  const double expect = 5.0 / 7.0 * kG * (std::sin(beta) - mu_r * std::cos(beta));
  EXPECT_NEAR(a, expect, 0.01 * expect);
  // rolling, not sliding: |Ft| = m·(2/7)·g·(sin β + 2.5 μr cos β) ≪ μ·m·g·cos β
  const Vec3 v = vel(b.s, b.id), w = spin(b.s, b.id);
  EXPECT_NEAR(v.x() - w.y() * arm(beta, b.m), 0.0, 1e-3 * v.x());
  report("incline 1.5 mu_r acceleration [m/s^2]", a, expect);
}

// Launched sliding with v0 = 0.2 m/s and no spin on a level wall, μ = 0.3, μr = 0.
// Sliding phase: v = v0 − μ g t, R ω = (5/2) μ g t, slip s = v − Rω = v0 − (7/2) μ g t.
// Expectation: slip stops at t* = 2v0/(7μg) = 19.4 ms with v = 5v0/7; afterwards the
// sphere rolls at constant 5v0/7. Measured: the first step where the slip velocity
// v_x − ω_y·a ≤ 0, and the mean v_x over [1.5 t*, 2.5 t*]. Tolerance 2 % on t* and on the
// speeds (requested "few %"); the discrete error is O(dt/t*) ≈ 3e-5.
TEST(Rolling, SlidingToRollingTransition) {
  const double mu = 0.3, v0 = 0.2;
  Ball b;
  setup(b, 0.0, mu, 0.0, v0, 0.0);
  const double a = arm(0.0, b.m);
  const double t_star = 2.0 * v0 / (7.0 * mu * kG);
  double t_roll = -1, v_roll = 0, sum = 0;
  long n = 0;
  while (b.s.time() < 2.5 * t_star) {
    b.s.step();
    const Vec3 v = vel(b.s, b.id), w = spin(b.s, b.id);
    if (t_roll < 0 && v.x() - w.y() * a <= 0.0) {
      t_roll = b.s.time() - 0.5 * b.s.params.dt;
      v_roll = v.x();
    }
    if (b.s.time() > 1.5 * t_star) { sum += v.x(); ++n; }
  }
  ASSERT_GT(t_roll, 0.0);
  EXPECT_NEAR(t_roll, t_star, 0.02 * t_star);
  EXPECT_NEAR(v_roll, 5.0 / 7.0 * v0, 0.02 * v0);
  EXPECT_NEAR(sum / n, 5.0 / 7.0 * v0, 0.02 * v0);
  report("slide->roll time t* [s]", t_roll, t_star);
  report("slide->roll speed at t* [m/s]", v_roll, 5.0 / 7.0 * v0);
  report("slide->roll mean speed after [m/s]", sum / n, 5.0 / 7.0 * v0);
}

// Rolling spring between two spheres (one step, below and at the cap), read from the
// contact record (moment on the record's first particle i):
//   M = ks·R̄²·(ω_j − ω_i)_bend·dt,  R̄ = R_i R_j/(R_i + R_j), twist (along n) free;
//   capped: |M| = μr·R̄·kn·δ along (ω_j − ω_i)_bend.
// Tolerance: 1e-12 relative plus 1e-14·R_i·kn·δ absolute — round-off of the increment,
// and of the record (contacts() may rebuild the moment as torque − arm × force, which
// carries the round-off of the much larger lever-arm term a·Fn).
TEST(Rolling, PairRollingSpringUsesReducedRadiusAndCap) {
  one_thread();
  for (const double w : {100.0, 1e9}) {  // below the cap; far above it
    Simulation s;
    s.params.contact.mu_roll = 0.1;
    s.params.contact.rolling = true;
    const double Ri = 2.5e-3, Rj = 1.5e-3, delta = 1e-6;
    const Vec3 n = Vec3(1, 1, 0).normalized();
    ParticleInit a, b;
    a.radius = Ri;
    b.radius = Rj;
    b.position = (Ri + Rj - delta) * n;
    b.spin = Vec3(0, 0, w) + 3.0 * w * n;  // bend part (0, 0, w); a twist part along n
    const ParticleId ia = s.particles.add(a);
    s.particles.add(b);
    s.params.dt = 1e-9;
    s.init();
    step_recording(s);
    const auto cs = s.contacts();
    ASSERT_EQ(cs.size(), 1u);
    const ContactRecord& c = cs[0];
    const double sgn = (c.id_i == ia) ? 1.0 : -1.0;  // ω_j − ω_i seen from the record's i
    const Vec3 wb = sgn * Vec3(0, 0, w);
    const double rbar = Ri * Rj / (Ri + Rj);
    const ContactParams& cp = s.params.contact;
    Vec3 want = cp.ks * rbar * rbar * s.params.dt * wb;
    const double cap = cp.mu_roll * rbar * cp.kn * c.overlap;
    if (want.norm() > cap) want *= cap / want.norm();
    const double tol = 1e-12 * want.norm() + 1e-14 * Ri * cp.kn * c.overlap;
    EXPECT_LT((c.moment - want).norm(), tol) << "w = " << w << ": " << c.moment.transpose()
                                                             << " vs " << want.transpose();
    EXPECT_NEAR(c.overlap, delta, 1e-9 * delta);
    report(w > 1e6 ? "pair rolling moment at cap" : "pair rolling moment below cap", c.moment.norm(), want.norm());
  }
}
