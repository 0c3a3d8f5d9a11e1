// Oblique impact of a sphere on a wall in gross sliding (μ = 0.3, no rolling resistance,
// no gravity, no damping).
//
// While the contact slides, the shear spring sits on the Coulomb cap |Fs| = μ·kn·δ = μ·Fn
// at every step, pointing against the slip, so the impulses obey |Jt| = μ·Jn exactly
// (only round-off). The friction torque a × Ft with the lever arm a = (R − δ/2)·n,
// n the unit vector from the centre to the wall, gives
//   I·Δω = a·(n × Jt) and m·Δv_t = Jt  ⇒  R·Δω = (5/2)·(a/R)·(n × Δv_t),
// with a/R = 1 − δ/(2R) ≥ 1 − 1.2e-5 here (kn = 5.5e8, v_n = 0.1 m/s, δmax = 5.6e-8 m).
//
// Gross sliding throughout requires the slip not to stop: the contact-point velocity
// changes by Δv_t + R·Δω×n = 3.5·Δv_t = 3.5·μ·(1+e)·v_n, so v_t0 > 7μ·v_n = 0.21 m/s;
// we use v_t0 = 0.5 m/s.
#include <gtest/gtest.h>

#include <cmath>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

struct Oblique {
  Vec3 dv = Vec3::Zero(), dw = Vec3::Zero(), v_in = Vec3::Zero(), v_out = Vec3::Zero();
  Vec3 slip_out = Vec3::Zero();  // contact-point velocity after the impact
  double m = 0, R = 0;
  double spring_impulse = 0;     // Σ kn·δ_k·dt over the steps (δ_k seen by the force pass)
};

Oblique slide_on_wall(double mu, const Vec3& vt0, double vn0, const Vec3& w0, double beta_n = 0.0,
                      double beta_s = 0.0) {
  one_thread();
  Simulation s;
  s.params.contact.beta_n = beta_n;
  s.params.contact.beta_s = beta_s;
  s.params.contact.mu = 0.5;  // particle–particle value; the wall's own friction applies
  s.params.contact.rolling = true;  // rolling is off at this wall: rolling_friction = 0
  const double R = 2.5e-3, rho = 2650.0;
  const double m = sphere_mass(R, rho);
  s.params.dt = kPi * std::sqrt(m / s.params.contact.kn) / 1000.0;
  s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ(), mu, 0.0));
  ParticleInit p;
  p.radius = R;
  p.density = rho;
  p.position = Vec3(0, 0, R + 0.37 * vn0 * s.params.dt);
  p.velocity = vt0 + Vec3(0, 0, -vn0);
  p.spin = w0;
  const ParticleId id = s.particles.add(p);
  s.init();
  Oblique o;
  o.m = m;
  o.R = R;
  o.v_in = vel(s, id);
  const Vec3 w_in = spin(s, id);
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    const double delta = R - pos(s, id).z();
    if (delta > 0) touched = true;
    if (touched && delta < -1e-9) break;
    if (delta > 0) o.spring_impulse += s.params.contact.kn * delta * s.params.dt;
    s.step();
  }
  o.v_out = vel(s, id);
  o.dv = o.v_out - o.v_in;
  o.dw = spin(s, id) - w_in;
  const Vec3 n(0, 0, -1);
  o.slip_out = o.v_out + spin(s, id).cross(R * n);
  o.slip_out.z() = 0;
  return o;
}

}  // namespace

// Expectation: Jt/Jn = μ; Jt antiparallel to the initial slip; R·Δω = 2.5·(n × Δv_t),
// n = −z (centre → contact); normal restitution 1.
// Tolerances: impulse ratio 1e-9 relative (exact per step, round-off over ~1000 steps);
// direction 1e-9; spin 5e-5 relative (lever arm R − δ/2 vs R: δmax/2R = 1.2e-5);
// restitution 1e-4 (as in the elastic normal impact).
TEST(ObliqueImpact, GrossSlidingImpulseRatioAndSpin) {
  const double mu = 0.3, vn0 = 0.1;
  const Vec3 that(std::cos(0.5), std::sin(0.5), 0.0);  // an arbitrary tangential direction
  const Oblique o = slide_on_wall(mu, 0.5 * that, vn0, Vec3::Zero());
  const double Jn = o.m * o.dv.z();
  const Vec3 Jt(o.m * o.dv.x(), o.m * o.dv.y(), 0.0);
  ASSERT_GT(Jn, 0.0);
  EXPECT_NEAR(Jt.norm() / Jn, mu, 1e-9 * mu);
  EXPECT_NEAR(Jt.normalized().dot(that), -1.0, 1e-9);  // friction opposes the slip
  EXPECT_NEAR(o.v_out.z() / vn0, 1.0, 1e-4);          // normal restitution unaffected
  // slip never stopped: the contact point still moves along +that after the impact
  EXPECT_GT(o.slip_out.dot(that), 0.0);
  const Vec3 n(0, 0, -1);
  const Vec3 dvt(o.dv.x(), o.dv.y(), 0.0);
  const Vec3 expect_Rdw = 2.5 * n.cross(dvt);
  EXPECT_LT((o.R * o.dw - expect_Rdw).norm(), 5e-5 * expect_Rdw.norm())
      << "R·Δω = " << (o.R * o.dw).transpose() << " expected " << expect_Rdw.transpose();
  // the spin about y is positive for a +x slide on a floor below (the sphere starts to
  // roll forward)
  EXPECT_GT(o.dw.dot(Vec3::UnitZ().cross(that)), 0.0);
  report("oblique |Jt|/Jn", Jt.norm() / Jn, mu);
  report("oblique |R dw| vs 2.5|dv_t|", (o.R * o.dw).norm(), expect_Rdw.norm());
  report("oblique R dw alignment error", (o.R * o.dw - expect_Rdw).norm() / expect_Rdw.norm(), 0.0);
  report("oblique normal restitution", o.v_out.z() / vn0, 1.0);
}

// Same with an initial backspin that keeps the slip going (slip speed v_t − R·ω larger
// than v_t): the friction direction follows the contact-point slip, not the centre velocity.
TEST(ObliqueImpact, GrossSlidingWithBackspin) {
  const double mu = 0.3, vn0 = 0.1, R = 2.5e-3;
  const Vec3 that = Vec3::UnitX();
  const Vec3 w0(0, -0.2 / R, 0);  // backspin: contact point moves at 0.3 + 0.2 m/s in +x
  const Oblique o = slide_on_wall(mu, 0.3 * that, vn0, w0);
  const double Jn = o.m * o.dv.z();
  const Vec3 Jt(o.m * o.dv.x(), o.m * o.dv.y(), 0.0);
  EXPECT_NEAR(Jt.norm() / Jn, mu, 1e-9 * mu);
  EXPECT_NEAR(Jt.normalized().dot(that), -1.0, 1e-9);
  const Vec3 n(0, 0, -1);
  const Vec3 expect_Rdw = 2.5 * n.cross(Vec3(o.dv.x(), o.dv.y(), 0.0));
  EXPECT_LT((o.R * o.dw - expect_Rdw).norm(), 5e-5 * expect_Rdw.norm());
  report("oblique+backspin |Jt|/Jn", Jt.norm() / Jn, mu);
}

// The shear dashpot is off in gross sliding (PFC convention), so with β_s = 0.5 the
// impulse ratio is still exactly μ (a dashpot acting in sliding would add
// 2β_s√(m ks)·v_t ≈ 150 N against a cap of at most 9 N, and break the ratio).
// With a normal dashpot β_n = 0.3 the Coulomb cap follows the spring part kn·δ, not the
// damped and clipped normal force: |Jt| = μ·Σ kn·δ_k·dt exactly, while |Jt|/Jn ≠ μ.
// Tolerances: 1e-9 relative (round-off); "≠" means off by more than 1 %.
TEST(ObliqueImpact, ShearDashpotOffInSlidingAndCapOnSpringForce) {
  const double mu = 0.3, vn0 = 0.1;
  const Vec3 that = Vec3::UnitX();
  {
    const Oblique o = slide_on_wall(mu, 0.5 * that, vn0, Vec3::Zero(), 0.0, 0.5);
    const double Jn = o.m * o.dv.z();
    const double Jt = o.m * std::hypot(o.dv.x(), o.dv.y());
    EXPECT_NEAR(Jt / Jn, mu, 1e-9 * mu);
    report("oblique beta_s=0.5: |Jt|/Jn", Jt / Jn, mu);
  }
  {
    const Oblique o = slide_on_wall(mu, 0.5 * that, vn0, Vec3::Zero(), 0.3, 0.0);
    const double Jn = o.m * o.dv.z();
    const double Jt = o.m * std::hypot(o.dv.x(), o.dv.y());
    EXPECT_NEAR(Jt, mu * o.spring_impulse, 1e-9 * Jt);
    EXPECT_GT(std::abs(Jt / Jn - mu), 0.01 * mu);
    report("oblique beta_n=0.3: |Jt| vs mu*sum(kn delta dt)", Jt, mu * o.spring_impulse);
    report("oblique beta_n=0.3: |Jt|/Jn (not mu)", Jt / Jn, mu);
  }
}

// The convention on its own, one evaluation of the law: the Coulomb and rolling caps are
// μ·kn·δ and μr·R̄·kn·δ (PFC linear / rrlinear), the linear spring part of the normal force
// without its dashpot. While the contact opens (v_n > 0) the dashpot lowers F_n below
// kn·δ, so a sliding contact then carries |F_t| > μ·|F_n|.
TEST(ContactLaw, CapsUseTheSpringNormalForceNotTheDampedOne) {
  ContactParams p;
  p.beta_n = 0.5;
  ContactKinematics k;
  k.n = Lane3(0, 0, 1);
  k.overlap = 1e-6;                 // [m]
  k.v_rel = Lane3(1.0, 0, 0.5);     // sliding at 1 m/s, opening at 0.5 m/s
  k.w_rel = Lane3(1e6, 0, 0);       // bending far past the rolling cap [rad/s]
  k.m_eff = 1.7e-4;                 // [kg]
  k.r_eff = 1.25e-3;                // [m]
  ContactHistory h;
  const ContactResult r = evaluate_contact(p, k, 1e-5, h);  // one step of 10 us: the spring passes both caps
  const double spring = p.kn * k.overlap;  // 550 N
  ASSERT_LT(r.fn, 0.9 * spring) << "the dashpot must lower F_n noticeably for the test to mean anything";
  EXPECT_NEAR(r.ft.norm(), p.mu * spring, 1e-12 * p.mu * spring);
  EXPECT_GT(r.ft.norm(), p.mu * r.fn);
  EXPECT_NEAR(r.moment.norm(), p.mu_roll * k.r_eff * spring, 1e-12 * p.mu_roll * k.r_eff * spring);
  EXPECT_GT(r.moment.norm(), p.mu_roll * k.r_eff * r.fn);
  report("cap on kn*delta: |F_t| / (mu |F_n|)", r.ft.norm() / (p.mu * r.fn), spring / r.fn);
}
