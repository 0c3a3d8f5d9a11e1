// Normal impact of a sphere on a wall and of two spheres (no gravity), against the
// analytic solution of the linear spring (–dashpot) oscillator.
//
// Time measurement: the engine evaluates forces at x(t_k), t_k = k·dt. We record the
// first and last step k whose configuration overlaps (or whose normal force is > 0).
// If the true interval is [t0, t1], then (k_last − k_first + 1)·dt lies within ±dt of
// t1 − t0; the leapfrog frequency error is O((ω dt)²) < 1e-5 relative here, far below dt.
// So durations are checked to 1.5·dt.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

constexpr double kR = 2.5e-3, kRho = 2650.0, kV0 = 0.1;

struct Impact {
  double dt = 0;
  double overlap_duration = 0;  // (last − first + 1)·dt over steps with δ > 0
  double force_duration = 0;    // same over steps with normal force > 0
  Vec3 dv1 = Vec3::Zero(), dv2 = Vec3::Zero();  // velocity changes of body 1 (and 2)
  Vec3 p_before = Vec3::Zero(), p_after = Vec3::Zero();  // linear momentum (two spheres)
  double vn_after = 0;          // separation speed along the normal (> 0)
};

// Duration counter.
struct Span {
  long first = -1, last = -1;
  void hit(long k) { if (first < 0) first = k; last = k; }
  double length(double dt) const { return first < 0 ? 0.0 : (last - first + 1) * dt; }
};

// Sphere (radius kR) hitting the plane z = 0 at normal speed kV0. dt = T0/steps_per_T,
// T0 = π√(m/kn). The start gap is a fraction of one step so the contact begins between
// two force evaluations.
Impact wall_impact(const ContactParams& cp, double alpha, int steps_per_T) {
  one_thread();
  Simulation s;
  s.params.contact = cp;
  s.params.local_damping = alpha;
  const double m = sphere_mass(kR, kRho);
  const double T0 = kPi * std::sqrt(m / cp.kn);
  s.params.dt = T0 / steps_per_T;
  s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  ParticleInit p;
  p.radius = kR;
  p.density = kRho;
  p.position = Vec3(0, 0, kR + 0.37 * kV0 * s.params.dt);
  p.velocity = Vec3(0, 0, -kV0);
  const ParticleId id = s.particles.add(p);
  s.init();
  Impact out;
  out.dt = s.params.dt;
  const Vec3 v_in = vel(s, id);
  Span ov, fo;
  for (long k = 0; k < 20 * steps_per_T; ++k) {
    const double delta = kR - pos(s, id).z();
    if (delta > 0) ov.hit(k);
    s.step();
    if (s.particles.f[idx(s, id)].z() > 0) fo.hit(k);
    if (ov.first >= 0 && delta < 0 && k > ov.last + 5) break;
  }
  out.overlap_duration = ov.length(out.dt);
  out.force_duration = fo.length(out.dt);
  out.dv1 = vel(s, id) - v_in;
  out.vn_after = vel(s, id).z();
  return out;
}

// Two spheres of unequal mass (R1 = 2.5 mm, ρ = 2650; R2 = 1.5 mm, ρ = 5000) approaching
// along x at relative speed kV0. v_frame is added to both (0 = centre-of-mass frame);
// `offset` moves sphere 2 sideways (oblique impact) and spin1 spins sphere 1.
Impact pair_impact(const ContactParams& cp, double alpha, int steps_per_T,
                   const Vec3& v_frame = Vec3::Zero(), double offset = 0.0,
                   const Vec3& spin1 = Vec3::Zero()) {
  one_thread();
  Simulation s;
  s.params.contact = cp;
  s.params.local_damping = alpha;
  const double R1 = kR, R2 = 1.5e-3, rho2 = 5000.0;
  const double m1 = sphere_mass(R1, kRho), m2 = sphere_mass(R2, rho2);
  const double ms = m1 * m2 / (m1 + m2);
  const double T0 = kPi * std::sqrt(ms / cp.kn);
  s.params.dt = T0 / steps_per_T;
  ParticleInit a, b;
  a.radius = R1; a.density = kRho;
  b.radius = R2; b.density = rho2;
  const double gap = 0.37 * kV0 * s.params.dt;
  const double dx = std::sqrt(std::pow(R1 + R2 + gap, 2) - offset * offset);
  a.position = Vec3(0, 0, 0);
  b.position = Vec3(dx, offset, 0);
  a.velocity = v_frame + Vec3(kV0 * m2 / (m1 + m2), 0, 0);
  b.velocity = v_frame - Vec3(kV0 * m1 / (m1 + m2), 0, 0);
  a.spin = spin1;
  const ParticleId ia = s.particles.add(a), ib = s.particles.add(b);
  s.init();
  Impact out;
  out.dt = s.params.dt;
  const Vec3 va = vel(s, ia), vb = vel(s, ib);
  out.p_before = m1 * va + m2 * vb;
  Span ov, fo;
  for (long k = 0; k < 20 * steps_per_T; ++k) {
    const Vec3 d = pos(s, ib) - pos(s, ia);
    const double delta = R1 + R2 - d.norm();
    if (delta > 0) ov.hit(k);
    s.step();
    // normal force on 1 is along −n, n = d/|d|
    if (s.particles.f[idx(s, ia)].dot(d) < 0) fo.hit(k);
    if (ov.first >= 0 && delta < 0 && k > ov.last + 5) break;
  }
  out.overlap_duration = ov.length(out.dt);
  out.force_duration = fo.length(out.dt);
  out.dv1 = vel(s, ia) - va;
  out.dv2 = vel(s, ib) - vb;
  out.p_after = m1 * vel(s, ia) + m2 * vel(s, ib);
  const Vec3 n = (pos(s, ib) - pos(s, ia)).normalized();
  out.vn_after = (vel(s, ib) - vel(s, ia)).dot(n);
  return out;
}

double pair_meff() {
  const double m1 = sphere_mass(kR, kRho), m2 = sphere_mass(1.5e-3, 5000.0);
  return m1 * m2 / (m1 + m2);
}

ContactParams elastic() {
  ContactParams cp;  // kn = ks = 5.5e8 (docs/spec.md §2.1), no dashpots
  cp.mu = 0.0;
  cp.rolling = false;
  return cp;
}

// Restitution of the linear spring–dashpot with the total normal force clipped at zero.
// δ(t) = (v0/ωd)·e^{−βω0 t}·sin(ωd t). The force kn·δ + c·δ' (c = 2β√(m* kn) = 2βω0 m*)
// vanishes when (1 − 2β²)/√(1−β²)·sin(ωd t) + 2β·cos(ωd t) = 0, i.e.
//   tan(ωd t*) = −2β√(1−β²)/(1 − 2β²)  ⇒  ωd t* = π − 2·arcsin β.
// With cos(ωd t*) = −(1−2β²), sin(ωd t*) = 2β√(1−β²):
//   δ'(t*) = v0·e^{−βω0 t*}·[cos − β/√(1−β²)·sin] = −v0·e^{−βω0 t*}
// so e = −δ'(t*)/v0 = exp(−β·(π − 2 arcsin β)/√(1−β²)).
// After t* the bodies fly apart with the force kn·δ + c·δ' < 0 clipped to zero (δ still
// > 0 for a while, so the overlap lasts longer than the force).
// The textbook unclipped value, valid if the dashpot could pull, is
//   e_unclipped = exp(−πβ/√(1−β²))
// (reached at ωd t = π, where δ returns to zero).
double restitution_clipped(double beta) {
  return std::exp(-beta * (kPi - 2.0 * std::asin(beta)) / std::sqrt(1.0 - beta * beta));
}
double force_time_clipped(double beta, double T0) {  // t*, T0 = π/ω0
  return (kPi - 2.0 * std::asin(beta)) / kPi * T0 / std::sqrt(1.0 - beta * beta);
}
double restitution_unclipped(double beta) {
  return std::exp(-kPi * beta / std::sqrt(1.0 - beta * beta));
}

}  // namespace

// ---------------------------------------------------------------- elastic

// Expectation: contact duration T = π√(m*/kn) (m* = m at a wall), restitution 1.
// Tolerances: duration 1.5·dt (see the file header; dt = T/1000); restitution 1e-4:
// leapfrog is symplectic, so the only energy error comes from the force switching on and
// off between steps — an O((ω dt)²) ≈ 1e-5 effect.
TEST(NormalImpact, WallElasticDurationAndRestitution) {
  const ContactParams cp = elastic();
  const Impact r = wall_impact(cp, 0.0, 1000);
  const double T = kPi * std::sqrt(sphere_mass(kR, kRho) / cp.kn);
  EXPECT_NEAR(r.overlap_duration, T, 1.5 * r.dt);
  EXPECT_NEAR(r.vn_after / kV0, 1.0, 1e-4);
  report("wall elastic duration [s]", r.overlap_duration, T);
  report("wall elastic restitution", r.vn_after / kV0, 1.0);
}

TEST(NormalImpact, PairElasticDurationAndRestitution) {
  const ContactParams cp = elastic();
  const Impact r = pair_impact(cp, 0.0, 1000);
  const double T = kPi * std::sqrt(pair_meff() / cp.kn);
  EXPECT_NEAR(r.overlap_duration, T, 1.5 * r.dt);
  EXPECT_NEAR(r.vn_after / kV0, 1.0, 1e-4);
  report("pair elastic duration [s]", r.overlap_duration, T);
  report("pair elastic restitution", r.vn_after / kV0, 1.0);
}

// ---------------------------------------------------------------- viscous dashpot

// Expectation: e = exp(−β(π − 2 arcsin β)/√(1−β²)) (clipped, derivation above) and the
// force acts for t* = (π − 2 arcsin β)/ωd. Tolerance on e: 1e-3 absolute. dt = T0/2000,
// ω0·dt = π/2000 = 1.6e-3; the dashpot sees v(t − dt/2) instead of v(t), a first-order
// error, and the clip instant is resolved to one step: both O(ω0 dt). t* to 1.5·dt.
// The test also checks the engine is NOT matching the unclipped formula (for β = 0.05 the
// two differ by 4e-3, for β = 0.5 by 0.13).
class DashpotImpact : public ::testing::TestWithParam<double> {};

TEST_P(DashpotImpact, WallRestitutionWithClipping) {
  const double beta = GetParam();
  ContactParams cp = elastic();
  cp.beta_n = beta;
  const Impact r = wall_impact(cp, 0.0, 2000);
  const double e = r.vn_after / kV0;
  const double T0 = kPi * std::sqrt(sphere_mass(kR, kRho) / cp.kn);
  EXPECT_NEAR(e, restitution_clipped(beta), 1e-3) << "beta " << beta;
  EXPECT_GT(std::abs(e - restitution_unclipped(beta)), 3e-3);
  EXPECT_NEAR(r.force_duration, force_time_clipped(beta, T0), 1.5 * r.dt);
  report(("wall beta=" + std::to_string(beta) + " restitution").c_str(), e, restitution_clipped(beta));
  report(("wall beta=" + std::to_string(beta) + " (unclipped formula)").c_str(), e, restitution_unclipped(beta));
  report(("wall beta=" + std::to_string(beta) + " force time t* [s]").c_str(), r.force_duration,
         force_time_clipped(beta, T0));
  // overlap outlasts the force: the bodies leave with δ > 0 and fly apart force-free
  EXPECT_GT(r.overlap_duration, r.force_duration + r.dt);
}

TEST_P(DashpotImpact, PairRestitutionWithClipping) {
  const double beta = GetParam();
  ContactParams cp = elastic();
  cp.beta_n = beta;
  const Impact r = pair_impact(cp, 0.0, 2000);
  const double e = r.vn_after / kV0;
  const double T0 = kPi * std::sqrt(pair_meff() / cp.kn);
  EXPECT_NEAR(e, restitution_clipped(beta), 1e-3) << "beta " << beta;
  EXPECT_GT(std::abs(e - restitution_unclipped(beta)), 3e-3);
  EXPECT_NEAR(r.force_duration, force_time_clipped(beta, T0), 1.5 * r.dt);
  report(("pair beta=" + std::to_string(beta) + " restitution").c_str(), e, restitution_clipped(beta));
  report(("pair beta=" + std::to_string(beta) + " force time t* [s]").c_str(), r.force_duration,
         force_time_clipped(beta, T0));
}

INSTANTIATE_TEST_SUITE_P(Beta, DashpotImpact, ::testing::Values(0.05, 0.2, 0.5));

// ---------------------------------------------------------------- local damping

// PFC local damping F_d = −α|F|sign(v): while loading (v against F) the force is scaled by
// (1+α), while unloading by (1−α). Energy ½ m v0² = ½ (1+α) kn δmax², ½ m v1² = ½ (1−α) kn δmax²:
//   e = √((1−α)/(1+α)),   T = (π/2)·√(m*/kn)·(1/√(1+α) + 1/√(1−α)).
// Tolerance on e: 1e-3 absolute — the sign of v flips inside one step, so the switch
// between the (1+α) and (1−α) branches is resolved to O(dt) (ω dt = π/2000 here, amplified
// by 1/(1−α) at α = 0.7); duration to 1.5·dt.
// For two spheres the test runs in the centre-of-mass frame, where both velocities flip
// sign together (local damping acts on lab-frame velocities, so in another frame the
// result would differ — that is the model, not an error).
class LocalDampingImpact : public ::testing::TestWithParam<double> {};

TEST_P(LocalDampingImpact, WallRestitution) {
  const double alpha = GetParam();
  const ContactParams cp = elastic();
  const Impact r = wall_impact(cp, alpha, 2000);
  const double m = sphere_mass(kR, kRho);
  EXPECT_NEAR(r.vn_after / kV0, std::sqrt((1 - alpha) / (1 + alpha)), 1e-3) << "alpha " << alpha;
  const double T = 0.5 * kPi * std::sqrt(m / cp.kn) * (1 / std::sqrt(1 + alpha) + 1 / std::sqrt(1 - alpha));
  EXPECT_NEAR(r.overlap_duration, T, 1.5 * r.dt);
  report(("wall alpha=" + std::to_string(alpha) + " restitution").c_str(), r.vn_after / kV0,
         std::sqrt((1 - alpha) / (1 + alpha)));
  report(("wall alpha=" + std::to_string(alpha) + " duration [s]").c_str(), r.overlap_duration, T);
}

TEST_P(LocalDampingImpact, PairRestitutionCentreOfMassFrame) {
  const double alpha = GetParam();
  const ContactParams cp = elastic();
  const Impact r = pair_impact(cp, alpha, 2000);
  EXPECT_NEAR(r.vn_after / kV0, std::sqrt((1 - alpha) / (1 + alpha)), 1e-3) << "alpha " << alpha;
  const double T = 0.5 * kPi * std::sqrt(pair_meff() / cp.kn) * (1 / std::sqrt(1 + alpha) + 1 / std::sqrt(1 - alpha));
  EXPECT_NEAR(r.overlap_duration, T, 1.5 * r.dt);
  report(("pair alpha=" + std::to_string(alpha) + " restitution").c_str(), r.vn_after / kV0,
         std::sqrt((1 - alpha) / (1 + alpha)));
  report(("pair alpha=" + std::to_string(alpha) + " duration [s]").c_str(), r.overlap_duration, T);
}

INSTANTIATE_TEST_SUITE_P(Alpha, LocalDampingImpact, ::testing::Values(0.1, 0.3, 0.7));

// ---------------------------------------------------------------- momentum

// Expectation: the pair force on j is exactly minus the force on i, so m1 v1 + m2 v2 is
// conserved; only the rounding of v += dt·F/m (≈ 1e-16 relative per step, ~2000 steps)
// remains. Tolerance 1e-12·m*·v0·(number of components). Unequal masses, a moving frame,
// an oblique (off-centre) impact with friction, a spin, normal and shear dashpots.
TEST(NormalImpact, PairMomentumConservedWithViscousDamping) {
  ContactParams cp;
  cp.beta_n = 0.3;
  cp.beta_s = 0.3;
  cp.mu = 0.5;
  cp.rolling = true;
  cp.mu_roll = 0.1;
  const Impact r = pair_impact(cp, 0.0, 1000, Vec3(0.03, -0.02, 0.05), 1.2e-3, Vec3(10, -20, 30));
  const double scale = pair_meff() * kV0;
  EXPECT_LT((r.p_after - r.p_before).norm(), 1e-12 * scale)
      << "Δp = " << (r.p_after - r.p_before).transpose();
  report("pair |Δp| / (m* v0)", (r.p_after - r.p_before).norm() / scale, 0.0);
  // and the collision did something
  EXPECT_GT(r.dv1.norm(), 0.1 * kV0 * 0.2);
}
