// The fragment geometry (docs/spec.md §2.3, physics/fragment_geometry.hpp): Apollonian
// children, what the replacement conserves and what it does not, the random orientation,
// the growth ramp and the sizes by generation. Tolerances are stated per test; "[measured]" lines print the
// measured errors for the verification record.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "crushbox/physics/fragment_geometry.hpp"
#include "stats_support.hpp"

using namespace crushbox;
using crushbox::testing::ks_critical_001;
using crushbox::testing::ks_statistic;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRho = 2650.0;  // [kg/m³]

void report(const char* what, double measured, double expected) {
  const double rel = expected != 0.0 ? measured / expected - 1.0 : measured;
  std::printf("[measured] %-48s measured % .10e expected % .10e rel.err % .3e\n", what, measured, expected, rel);
}

double volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }  // [m³]


// A random parent: R in [0.5, 2.5] mm, centre within 0.1 m, |v| ~ 0.1 m/s, |ω| ~ 50 rad/s
// (so |ω|·R ~ |v|/1: both terms of the children's velocity matter).
SphereState random_parent(std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SphereState p;
  p.r = 1.5e-3 + 1.0e-3 * u(g);
  p.x = 0.1 * Vec3(u(g), u(g), u(g));
  p.v = 0.1 * Vec3(u(g), u(g), u(g));
  p.w = 50.0 * Vec3(u(g), u(g), u(g));
  p.m = kRho * volume(p.r);
  return p;
}

Mat3 random_rotation(std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double a = u(g), b = u(g), c = u(g);
  return uniform_rotation(a, b, c);
}

}  // namespace

// Children are tangent to each other (centre distance = 2ρ) and inscribed in the parent
// (|x_k − c| + ρ = R), 200 random parents and orientations. Tolerance 1e-12·R.
TEST(FragmentGeometry, TangentToEachOtherAndToTheParent) {
  std::mt19937_64 g(11);
  double worst_pair = 0.0, worst_parent = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const SphereState p = random_parent(g);
    const auto ch = apollonian_children(p, random_rotation(g));
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(ch[i].r, (std::sqrt(6.0) - 2.0) * p.r, 1e-15 * p.r);
      const double e_parent = std::abs((ch[i].x - p.x).norm() + ch[i].r - p.r);
      EXPECT_LT(e_parent, 1e-12 * p.r);
      worst_parent = std::max(worst_parent, e_parent / p.r);
      for (int j = i + 1; j < 4; ++j) {
        const double e_pair = std::abs((ch[i].x - ch[j].x).norm() - (ch[i].r + ch[j].r));
        EXPECT_LT(e_pair, 1e-12 * p.r);
        worst_pair = std::max(worst_pair, e_pair / p.r);
      }
    }
  }
  report("child-child gap / R, worst", worst_pair, 0.0);
  report("child-parent gap / R, worst", worst_parent, 0.0);
  report("child radius / R", child_radius_ratio(), 0.44948974278317809820);
  report("child offset / R", child_offset_ratio(), 0.55051025721682190180);
}

// Mass is conserved exactly: m/4 = 0.25·m is exact (power of two) and four equal terms
// add back to m exactly whether summed left to right ((2x + x) + x: the tie cases of 3x
// need an even significand, for which 4x is the even neighbour) or pairwise. Checked with
// == on the children's masses and on 100,000 random masses spanning 1e-9..1e-3 kg.
TEST(FragmentGeometry, MassConservedExactly) {
  std::mt19937_64 g(12);
  for (int trial = 0; trial < 100; ++trial) {
    const SphereState p = random_parent(g);
    const auto ch = apollonian_children(p, random_rotation(g));
    EXPECT_EQ(((ch[0].m + ch[1].m) + ch[2].m) + ch[3].m, p.m);
    EXPECT_EQ((ch[0].m + ch[1].m) + (ch[2].m + ch[3].m), p.m);
  }
  std::uniform_real_distribution<double> e(-9.0, -3.0);
  long bad = 0;
  for (int k = 0; k < 100000; ++k) {
    const double m = std::pow(10.0, e(g));
    const double q = 0.25 * m;
    bad += (((q + q) + q) + q != m) + ((q + q) + (q + q) != m);
  }
  EXPECT_EQ(bad, 0);
  report("random masses whose 4 quarters miss m", static_cast<double>(bad), 0.0);
}

// After growth each child has radius R/4^(1/3) and the four volumes add up to the
// parent's: 1e-12 relative. Same for the generation diameters' volumes.
TEST(FragmentGeometry, VolumeConservedAfterGrowth) {
  double worst = 0.0;
  for (double R : {2.5e-3, 1.575e-3, 0.99e-3, 0.625e-3, 1.234567e-3}) {
    const double rf = fragment_final_radius(R);
    const double rel = 4.0 * volume(rf) / volume(R) - 1.0;
    EXPECT_LT(std::abs(rel), 1e-12);
    worst = std::max(worst, std::abs(rel));
  }
  report("4 V(child final) / V(parent) - 1, worst", worst, 0.0);
  report("final child radius / R", fragment_radius_ratio(), 0.62996052494743658238);
}

// Linear momentum: Σ (m/4)(v + ω × r_k) = m v because Σ r_k = 0 (the centres' mean is
// the parent centre). Tolerance 1e-12 relative to m·(|v| + |ω| R); the centres' mean
// equals c to 1e-15·R.
TEST(FragmentGeometry, LinearMomentumConserved) {
  std::mt19937_64 g(13);
  double worst = 0.0, worst_mean = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const SphereState p = random_parent(g);
    const auto ch = apollonian_children(p, random_rotation(g));
    Vec3 P = Vec3::Zero(), sum_r = Vec3::Zero();
    for (const auto& c : ch) {
      P += c.m * c.v;
      sum_r += c.x - p.x;
    }
    const double scale = p.m * (p.v.norm() + p.w.norm() * p.r);
    const double err = (P - p.m * p.v).norm() / scale;
    EXPECT_LT(err, 1e-12);
    EXPECT_LT((0.25 * sum_r).norm(), 1e-15 * p.r + 1e-16 * p.x.norm());
    worst = std::max(worst, err);
    worst_mean = std::max(worst_mean, (0.25 * sum_r).norm() / p.r);
  }
  report("|Σ m v_child − m v| / (m(|v|+|ω|R)), worst", worst, 0.0);
  report("|mean child centre − c| / R, worst", worst_mean, 0.0);
}

// Angular momentum is NOT conserved by the rule of docs/spec.md §2.3 (children inherit v + ω × r and ω):
// about the parent centre the children carry orbital (2/3)·m·a²·ω plus spin
// (2/5)·m·ρ²·ω against the parent's (2/5)·m·R²·ω, i.e. (35 − 14√6) = 0.70714 of it; the
// rotational-plus-orbital kinetic energy has the same ratio (translation ½ m v² is
// kept). The test asserts these closed forms (1e-12 relative), so that any change to the
// rule shows; the part c × m v of the angular momentum about the origin is kept (1e-12).
// The integrator's energy budget must book the loss (see the header for the √6·ω option).
TEST(FragmentGeometry, AngularMomentumAndEnergyClosedForm) {
  std::mt19937_64 g(14);
  const double ratio = children_angular_momentum_ratio();
  double worst_L = 0.0, worst_E = 0.0, worst_O = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const SphereState p = random_parent(g);
    const auto ch = apollonian_children(p, random_rotation(g));
    const Vec3 L_parent = 0.4 * p.m * p.r * p.r * p.w;  // about c [kg·m²/s]
    Vec3 L = Vec3::Zero(), L_origin = Vec3::Zero();
    double E = 0.0;
    for (const auto& c : ch) {
      const Vec3 spin = 0.4 * c.m * c.r * c.r * c.w;
      L += c.m * (c.x - p.x).cross(c.v) + spin;
      L_origin += c.m * c.x.cross(c.v) + spin;
      E += 0.5 * c.m * c.v.squaredNorm() + 0.5 * 0.4 * c.m * c.r * c.r * c.w.squaredNorm();
    }
    const double eL = (L - ratio * L_parent).norm() / L_parent.norm();
    // origin: c × m v + (the same about-c part)
    const Vec3 L_origin_want = p.x.cross(p.m * p.v) + ratio * L_parent;
    const double eO = (L_origin - L_origin_want).norm() / (p.m * p.x.norm() * p.v.norm() + L_parent.norm());
    const double E_rot_parent = 0.5 * 0.4 * p.m * p.r * p.r * p.w.squaredNorm();
    const double E_want = 0.5 * p.m * p.v.squaredNorm() + ratio * E_rot_parent;
    const double eE = std::abs(E / E_want - 1.0);
    EXPECT_LT(eL, 1e-12);
    EXPECT_LT(eO, 1e-12);
    EXPECT_LT(eE, 1e-12);
    worst_L = std::max(worst_L, eL);
    worst_O = std::max(worst_O, eO);
    worst_E = std::max(worst_E, eE);
  }
  // the alternative rule of the header: child spin √6·ω would conserve L at birth,
  // (5/3)(a/R)² + √6·(ρ/R)² = 1
  const double a = child_offset_ratio(), rho = child_radius_ratio();
  EXPECT_NEAR(5.0 / 3.0 * a * a + std::sqrt(6.0) * rho * rho, 1.0, 1e-14);
  report("L_children/L_parent about c (35-14√6)", ratio, 0.70714360103550663);
  report("|L − (35−14√6) L_parent| / |L_parent|, worst", worst_L, 0.0);
  report("about origin, rel. error vs c×mv + ratio·L, worst", worst_O, 0.0);
  report("kinetic energy vs closed form, worst rel.", worst_E, 0.0);
}

// The orientation is uniform over rotations: for 10,000 rotations from the counter-based
// streams (fragment_rotation, one parent id each), the z component of a rotated axis is
// uniform on [−1, 1] (KS, α = 0.001) and the rotation angle θ has the Haar CDF
// (θ − sin θ)/π (KS, α = 0.001). Every matrix is orthonormal with det +1 to 1e-14.
TEST(FragmentGeometry, RandomOrientationIsUniform) {
  const std::size_t n = 10000;
  std::vector<double> z(n), zx(n), angle(n);
  double worst_orth = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Mat3 Q = fragment_rotation(99, static_cast<std::int64_t>(i));
    worst_orth = std::max({worst_orth, (Q.transpose() * Q - Mat3::Identity()).cwiseAbs().maxCoeff(),
                           std::abs(Q.determinant() - 1.0)});
    z[i] = (Q * Vec3::UnitZ()).z();
    zx[i] = (Q * Vec3::UnitX()).z();
    angle[i] = std::acos(std::clamp(0.5 * (Q.trace() - 1.0), -1.0, 1.0));
  }
  EXPECT_LT(worst_orth, 1e-14);
  const double crit = ks_critical_001(n);
  const double Dz = ks_statistic(z, [](double x) { return 0.5 * (x + 1.0); });
  const double Dzx = ks_statistic(zx, [](double x) { return 0.5 * (x + 1.0); });
  const double Da = ks_statistic(angle, [](double t) { return (t - std::sin(t)) / kPi; });
  EXPECT_LT(Dz, crit);
  EXPECT_LT(Dzx, crit);
  EXPECT_LT(Da, crit);
  report("KS D, z of rotated z axis vs U[-1,1]", Dz, crit);
  report("KS D, z of rotated x axis vs U[-1,1]", Dzx, crit);
  report("KS D, rotation angle vs Haar", Da, crit);
  report("orthonormality / det error, worst", worst_orth, 0.0);
  // reproducible: the same parent id gives the same rotation
  EXPECT_EQ(fragment_rotation(99, 7), fragment_rotation(99, 7));
}

// Sizes by generation (docs/spec.md §2.3): 5.0 → 3.15 → 1.98 → 1.25 → 0.79 mm, i.e. 5·0.62996^g,
// matched at the printed precision (±0.005 mm). generation_diameter gives exactly 1.25 mm
// at g = 3; the repeated product of three fragment_final_radius agrees with it to 1e-15
// relative (it lands 1 ulp above 1.25 mm: reported, see should_crush at d_lim = 1.25 mm).
TEST(FragmentGeometry, SizesByGeneration) {
  const double listed_mm[] = {5.0, 3.15, 1.98, 1.25, 0.79};
  double r_chain = 2.5e-3;  // [m]
  for (int gen = 0; gen < 5; ++gen) {
    const double d = generation_diameter(5.0e-3, gen);
    EXPECT_NEAR(d * 1e3, listed_mm[gen], 0.005) << "generation " << gen;
    EXPECT_NEAR(d, 5.0e-3 * std::pow(0.62996, gen), 5.0e-3 * 1e-5 * gen);  // the rounded ratio
    EXPECT_NEAR(2.0 * r_chain, d, 1e-15 * d);
    std::printf("[measured] generation %d: d = %.17g mm (chain of final radii: %.17g mm)\n", gen, d * 1e3,
                2.0 * r_chain * 1e3);
    r_chain = fragment_final_radius(r_chain);
  }
  EXPECT_EQ(generation_diameter(5.0e-3, 3), 1.25e-3);
}

// Growth ramp: exactly r0 at k = 0 and exactly r1 from k = n, monotone, smoothstep with
// zero rate at both ends (the first step moves 3/n² − 2/n³ of the way, to 1e-14 absolute:
// the difference r(1) − r0 cancels ~ulp(r0)/(r1 − r0) ≈ 5e-16) and the midpoint at half
// way; linear for comparison.
TEST(FragmentGeometry, GrowthSchedule) {
  const double R = 2.5e-3;
  const double r0 = child_radius_ratio() * R, r1 = fragment_final_radius(R);
  const long n = 1000;
  EXPECT_EQ(growth_radius(r0, r1, 0, n), r0);
  EXPECT_EQ(growth_radius(r0, r1, n, n), r1);
  EXPECT_EQ(growth_radius(r0, r1, n + 5, n), r1);
  EXPECT_EQ(growth_radius(r0, r1, 3, 0), r1);  // no ramp: grown at once
  double prev = r0;
  for (long k = 1; k <= n; ++k) {
    const double r = growth_radius(r0, r1, k, n);
    ASSERT_GT(r, prev);
    prev = r;
  }
  const double first = (growth_radius(r0, r1, 1, n) - r0) / (r1 - r0);
  const double t = 1.0 / n;
  EXPECT_NEAR(first, 3 * t * t - 2 * t * t * t, 1e-14);
  EXPECT_NEAR(growth_fraction(n / 2, n), 0.5, 1e-15);
  EXPECT_NEAR(growth_fraction(n / 4, n, GrowthRamp::linear), 0.25, 1e-15);
  report("smoothstep: first-step fraction (3t²−2t³, t=1/n)", first, 3 * t * t - 2 * t * t * t);
  report("growth from r0/R to r1/R: r1/r0", r1 / r0, std::cbrt(0.25) / (std::sqrt(6.0) - 2.0));
}
