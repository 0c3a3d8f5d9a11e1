// The crush criterion (docs/spec.md §2.2, physics/crush_criterion.hpp): octahedral shear
// stress of the particle average stress, Weibull strengths with the size effect,
// counter-based draws.
// Each test states its expectation and tolerance; measured errors are printed as
// "[measured]" lines for the verification record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "crushbox/physics/crush_criterion.hpp"
#include "crushbox/physics/fragment_geometry.hpp"
#include "stats_support.hpp"

using namespace crushbox;
using crushbox::testing::ks_critical_001;
using crushbox::testing::ks_statistic;

namespace {

constexpr double kPi = 3.14159265358979323846;

void report(const char* what, double measured, double expected) {
  const double rel = expected != 0.0 ? measured / expected - 1.0 : measured;
  std::printf("[measured] %-48s measured % .10e expected % .10e rel.err % .3e\n", what, measured, expected, rel);
}

double sphere_volume_d(double d) { return kPi * d * d * d / 6.0; }  // [m³]


// Average stress the engine way: σ = (1/V)·Σ_c sym((x_c − x_p) ⊗ F_c) [Pa], lever arms
// and forces in [m] and [N].
Sym3 particle_stress(const std::vector<Vec3>& arms, const std::vector<Vec3>& forces, double volume) {
  Sym3 s;
  for (std::size_t c = 0; c < arms.size(); ++c) s.add_sym_outer(arms[c], forces[c], 1.0);
  s *= 1.0 / volume;
  return s;
}

Mat3 random_rotation(std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double a = u(g), b = u(g), c = u(g);
  return uniform_rotation(a, b, c);
}

}  // namespace

// Two opposite compressive forces F [N] on a sphere of diameter d [m] along a unit axis n:
// x_c = ±(d/2)·n carries F = ∓F·n. Then σ = (1/V)·[(d/2)(−F) + (−d/2)(F)]·n⊗n
// = −(d·F/V)·n⊗n with V = π d³/6, i.e. principal stresses (−6F/(π d²), 0, 0), and eq. 1
// gives q = ⅓·√(2·(6F/(π d²))²) = (2√2/π)·F/d². Tolerance 1e-12 relative (round-off only).
TEST(OctahedralShear, TwoOpposingForcesOnASphere) {
  const double d = 5.0e-3, F = 120.0;
  const double q_want = 2.0 * std::sqrt(2.0) / kPi * F / (d * d);
  std::mt19937_64 g(1);
  std::vector<Vec3> axes = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
  for (int k = 0; k < 20; ++k) axes.push_back(random_rotation(g) * Vec3::UnitZ());
  double worst = 0.0, worst_principal = 0.0;
  for (const Vec3& n : axes) {
    const Sym3 s = particle_stress({0.5 * d * n, -0.5 * d * n}, {-F * n, F * n}, sphere_volume_d(d));
    const double q = octahedral_shear_stress(s);
    const double qp = octahedral_shear_stress_principal(principal_stresses(s));
    EXPECT_NEAR(q, q_want, 1e-12 * q_want);
    EXPECT_NEAR(qp, q_want, 1e-12 * q_want);
    worst = std::max(worst, std::abs(q / q_want - 1.0));
    worst_principal = std::max(worst_principal, std::abs(qp / q_want - 1.0));
  }
  report("two forces: worst rel. error of q (invariants)", worst, 0.0);
  report("two forces: worst rel. error of q (eigenvalues)", worst_principal, 0.0);
  report("two forces: q for F = 120 N, d = 5 mm [Pa]", q_want, 2.0 * std::sqrt(2.0) / kPi * F / (d * d));
}

// Equal compressive forces F along ±x, ±y, ±z: σ = −(d/2)(F/V)·Σ n⊗n = −(d F/V)·I,
// isotropic, so q = 0; likewise a regular tetrahedron of 4 contacts (Σ e e ᵀ = 4/3·I).
// Rotated at random, q is zero up to round-off: tolerance 1e-13·|mean stress|.
TEST(OctahedralShear, SymmetricContactSetsGiveZero) {
  const double d = 5.0e-3, F = 80.0, V = sphere_volume_d(d);
  std::vector<Vec3> six = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ()};
  std::vector<Vec3> tet;
  for (const Vec3& e : tetrahedron_vertices()) tet.push_back(e);
  std::mt19937_64 g(2);
  double worst = 0.0;
  for (const auto* set : {&six, &tet}) {
    for (int trial = 0; trial < 50; ++trial) {
      const Mat3 rot = trial == 0 ? Mat3::Identity() : random_rotation(g);
      std::vector<Vec3> arms, forces;
      for (const Vec3& n0 : *set) {
        const Vec3 n = rot * n0;
        arms.push_back(0.5 * d * n);
        forces.push_back(-F * n);
      }
      const Sym3 s = particle_stress(arms, forces, V);
      const double p = std::abs(mean_stress(s));
      const double q = octahedral_shear_stress(s);
      EXPECT_LE(q, 1e-13 * p);
      if (trial == 0) {
        EXPECT_EQ(q, 0.0);  // axis-aligned: the diagonal is exactly equal
      }
      worst = std::max(worst, q / p);
    }
  }
  report("symmetric sets: worst q / |p|", worst, 0.0);
}

// A random asymmetric contact set (7 contacts, compressive normal parts, random tangential
// parts) and the same set rotated rigidly (arms and forces by one rotation Q): σ' = Q σ Qᵀ,
// so q must not change. Tolerance 1e-12 relative.
TEST(OctahedralShear, InvariantUnderRotationOfTheContactSet) {
  const double d = 5.0e-3, V = sphere_volume_d(d);
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> arms, forces;
  for (int c = 0; c < 7; ++c) {
    const Vec3 n = Vec3(u(g), u(g), u(g)).normalized();
    const Vec3 t = Vec3(u(g), u(g), u(g)).cross(n);
    arms.push_back((0.5 * d - 1e-6 * (1.5 + u(g))) * n);       // overlap ~ μm
    forces.push_back(-(100.0 + 60.0 * u(g)) * n + 20.0 * t);  // [N]
  }
  const double q_ref = octahedral_shear_stress(particle_stress(arms, forces, V));
  ASSERT_GT(q_ref, 1e5);
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Mat3 rot = random_rotation(g);
    std::vector<Vec3> ra, rf;
    for (std::size_t c = 0; c < arms.size(); ++c) {
      ra.push_back(rot * arms[c]);
      rf.push_back(rot * forces[c]);
    }
    const double q = octahedral_shear_stress(particle_stress(ra, rf, V));
    EXPECT_NEAR(q, q_ref, 1e-12 * q_ref);
    worst = std::max(worst, std::abs(q / q_ref - 1.0));
  }
  report("rotated contact set: worst rel. change of q", worst, 0.0);
}

// The component (invariant) formula equals eq. 1 evaluated on the eigenvalues, and
// √(2·J2/3): 1e-12 relative on random tensors with q ~ |σ|. A nearly isotropic tensor
// (p = −1 MPa, deviator ~1 Pa, off-diagonal terms so that the eigen-solver must rotate)
// shows why the invariant form is used: it stays exact (the differences of the diagonal
// are exact) while the eigenvalue route loses ~log10(|p|/q) digits (measured ~1e-10).
TEST(OctahedralShear, InvariantFormulaEqualsPrincipalFormula) {
  std::mt19937_64 g(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0, worst_j2 = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    Sym3 s;
    s.xx = -1e6 + 5e5 * u(g); s.yy = -1e6 + 5e5 * u(g); s.zz = -1e6 + 5e5 * u(g);
    s.yz = 3e5 * u(g); s.xz = 3e5 * u(g); s.xy = 3e5 * u(g);
    const double q = octahedral_shear_stress(s);
    const double qp = octahedral_shear_stress_principal(principal_stresses(s));
    const double qj = std::sqrt(2.0 * deviatoric_j2(s) / 3.0);
    EXPECT_NEAR(q, qp, 1e-12 * qp);
    EXPECT_NEAR(q, qj, 1e-12 * qp);
    worst = std::max(worst, std::abs(q / qp - 1.0));
    worst_j2 = std::max(worst_j2, std::abs(q / qj - 1.0));
  }
  report("invariant vs eigenvalue q: worst rel. diff", worst, 0.0);
  report("invariant vs sqrt(2 J2/3): worst rel. diff", worst_j2, 0.0);

  Sym3 near_iso;
  near_iso.xx = -1e6 + 1.0; near_iso.yy = -1e6; near_iso.zz = -1e6;  // [Pa]
  near_iso.xy = 0.5; near_iso.yz = 0.25;                               // [Pa]
  const double q_exact = std::sqrt(1.0 + 0.0 + 1.0 + 6.0 * (0.25 + 0.0625)) / 3.0;  // [Pa]
  const double q_inv = octahedral_shear_stress(near_iso);
  EXPECT_NEAR(q_inv, q_exact, 1e-12 * q_exact);
  report("near-isotropic: q from invariants [Pa]", q_inv, q_exact);
  report("near-isotropic: q from eigenvalues [Pa]", octahedral_shear_stress_principal(principal_stresses(near_iso)),
         q_exact);
}

// 10,000 counter-based strengths per size (5, 3.15, 1.98 mm) against the Weibull CDF
// F(q) = 1 − survival_probability(d, q) = 1 − exp(−(d/d0)³·(q/q0)^m): one-sample KS at
// α = 0.001. Ids are disjoint per size, as particles would be.
TEST(WeibullStrength, KolmogorovSmirnovPerSize) {
  const StrengthParams p{4.5e6, 3.3, 3.0e-3, false};
  const std::uint64_t seed = 20260101;
  const std::size_t n = 10000;
  std::int64_t id = 0;
  for (double d : {5.0e-3, 3.15e-3, 1.98e-3}) {
    std::vector<double> q(n);
    for (double& x : q) x = particle_strength(p, seed, id++, d);
    const double D = ks_statistic(q, [&](double x) { return 1.0 - survival_probability(p, d, x); });
    const double crit = ks_critical_001(n);
    EXPECT_LT(D, crit) << "d = " << d;
    char what[64];
    std::snprintf(what, sizeof what, "KS D, Weibull strengths, d = %.2f mm", d * 1e3);
    report(what, D, crit);
  }
}

// Survival at q = q0 for d = d0 is exp(−1) = 0.36788 (q0 is the 37 % strength). 100,000
// draws: binomial standard error √(p(1−p)/n) = 0.00152; tolerance 4σ. Also at two other
// (d, q) points against survival_probability.
TEST(WeibullStrength, SurvivalFractions) {
  const StrengthParams p{3.0e6, 3.3, 3.0e-3, false};
  const std::uint64_t seed = 77;
  const std::size_t n = 100000;
  struct Case { double d, q; };
  std::int64_t id = 0;
  for (const Case c : {Case{3.0e-3, 3.0e6}, Case{5.0e-3, 2.0e6}, Case{1.98e-3, 5.0e6}}) {
    std::size_t survived = 0;
    for (std::size_t k = 0; k < n; ++k) survived += particle_strength(p, seed, id++, c.d) > c.q;
    const double frac = static_cast<double>(survived) / n;
    const double want = survival_probability(p, c.d, c.q);
    const double sigma = std::sqrt(want * (1.0 - want) / n);
    EXPECT_NEAR(frac, want, 4.0 * sigma) << "d = " << c.d << " q = " << c.q;
    char what[64];
    std::snprintf(what, sizeof what, "survival fraction d=%.2f mm q=%.1f MPa", c.d * 1e3, c.q * 1e-6);
    report(what, frac, want);
  }
  EXPECT_NEAR(survival_probability(p, p.d0, p.q0), std::exp(-1.0), 1e-15);
}

// The deterministic option: U = 1/e, i.e. q_lim = q0·(d/d0)^(−3/m) exactly, whatever u;
// q_lim = q0 exactly at d = d0; and the same value as the Weibull formula at u = 1/e
// (to 1e-15 relative: −ln(e^−1) is 1 up to an ulp).
TEST(WeibullStrength, DeterministicOption) {
  StrengthParams p{5.0e6, 3.3, 3.0e-3, true};
  for (double d : {5.0e-3, 3.15e-3, 1.98e-3, 1.25e-3}) {
    const double want = p.q0 * std::pow(d / p.d0, -3.0 / p.m);
    EXPECT_EQ(weibull_strength(p, d, 0.123), want);
    EXPECT_EQ(weibull_strength(p, d, 1.0), want);
    EXPECT_EQ(survival_probability(p, d, std::nextafter(want, 0.0)), 1.0);
    EXPECT_EQ(survival_probability(p, d, want), 0.0);
    StrengthParams r = p;
    r.deterministic = false;
    EXPECT_NEAR(weibull_strength(r, d, std::exp(-1.0)), want, 1e-15 * want);
  }
  EXPECT_EQ(weibull_strength(p, p.d0, 0.5), p.q0);
  // larger particles are weaker: f(5 mm) = (5/3)^(−3/3.3) = 0.6285
  report("size factor f(5 mm)", strength_size_factor(p, 5.0e-3), std::pow(5.0 / 3.0, -3.0 / 3.3));
}

// strength_uniform: in (0, 1], reproducible, a pure function of (seed, id); the mapping's
// ends are 2^−53 (word 0) and exactly 1 (all bits set); 100,000 consecutive ids pass a KS
// test against U(0, 1] at α = 0.001; lag-1 correlation and the correlation between two
// seeds and between two streams are within 4/√n of zero (the standard error is 1/√n).
TEST(CounterRandom, UniformReproducibleIndependent) {
  EXPECT_EQ(unit_interval_open0(0), 0x1.0p-53);
  EXPECT_EQ(unit_interval_open0(~std::uint64_t{0}), 1.0);
  const std::size_t n = 100000;
  const std::uint64_t seed = 12345;
  std::vector<double> a(n), b(n), c(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = strength_uniform(seed, static_cast<std::int64_t>(i));
    b[i] = strength_uniform(seed + 1, static_cast<std::int64_t>(i));
    c[i] = counter_uniform(seed, static_cast<std::int64_t>(i), RandomStream::rotation_1);
    ASSERT_GT(a[i], 0.0);
    ASSERT_LE(a[i], 1.0);
  }
  // reproducible and order independent: evaluated again in reverse order
  for (std::size_t i = n; i-- > 0;) ASSERT_EQ(strength_uniform(seed, static_cast<std::int64_t>(i)), a[i]);
  const double D = ks_statistic(a, [](double x) { return x; });
  EXPECT_LT(D, ks_critical_001(n));
  report("KS D, strength_uniform vs U(0,1]", D, ks_critical_001(n));
  auto corr = [&](const std::vector<double>& x, const std::vector<double>& y, std::size_t lag) {
    double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
    const std::size_t m = x.size() - lag;
    for (std::size_t i = 0; i < m; ++i) {
      sx += x[i]; sy += y[i + lag]; sxy += x[i] * y[i + lag]; sxx += x[i] * x[i]; syy += y[i + lag] * y[i + lag];
    }
    const double cov = sxy / m - sx / m * sy / m;
    return cov / std::sqrt((sxx / m - sx / m * sx / m) * (syy / m - sy / m * sy / m));
  };
  const double tol = 4.0 / std::sqrt(static_cast<double>(n));
  const double c_lag = corr(a, a, 1), c_seed = corr(a, b, 0), c_stream = corr(a, c, 0);
  EXPECT_LT(std::abs(c_lag), tol);
  EXPECT_LT(std::abs(c_seed), tol);
  EXPECT_LT(std::abs(c_stream), tol);
  report("lag-1 correlation of consecutive ids", c_lag, 0.0);
  report("correlation seed vs seed+1", c_seed, 0.0);
  report("correlation strength vs rotation stream", c_stream, 0.0);
  // fixed values: a change of the generator would silently change every run's strengths
  std::printf("[measured] strength_uniform(12345, 0..2) = %.17g %.17g %.17g\n", a[0], a[1], a[2]);
}

// The crush decision q ≥ q_lim && d > d_lim, at its edges (d_lim = 1.0 mm, docs/spec.md §2.2).
TEST(CrushDecision, Edges) {
  const double d_lim = 1.0e-3;
  EXPECT_TRUE(should_crush(2.0e6, 2.0e6, 5.0e-3, d_lim));    // q = q_lim crushes
  EXPECT_FALSE(should_crush(std::nextafter(2.0e6, 0.0), 2.0e6, 5.0e-3, d_lim));
  EXPECT_FALSE(should_crush(9.0e6, 2.0e6, 1.0e-3, d_lim));   // d = d_lim does not
  EXPECT_TRUE(should_crush(9.0e6, 2.0e6, 1.25e-3, d_lim));   // generation 3 (1.25 mm) does
  EXPECT_FALSE(should_crush(9.0e6, 2.0e6, 0.7875e-3, d_lim));  // generation 4 does not
}
