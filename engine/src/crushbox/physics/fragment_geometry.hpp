// The fragment geometry of docs/spec.md §2.3 [paper, Fig. 6]: a crushed parent becomes four
// equal, mutually tangent spheres inscribed in it (the first Apollonian generation), at a random
// orientation; their radii are then ramped up to R/4^(1/3) so that the total volume is
// the parent's ("linear expansion"). Plain functions of plain values: no particle system
// (core/fragment_replacement.* applies them in a run).
//
// Geometry (parent radius R): the four centres are the vertices of a regular tetrahedron
// of circumradius a = (3 − √6)·R about the parent centre, child radius ρ = (√6 − 2)·R.
//   tangent to the parent:  a + ρ = R;
//   tangent to each other:  edge = a·√(8/3) = (3√(8/3) − 4)·R = (2√6 − 4)·R = 2ρ.
//
// Units: positions and radii [m], velocities [m/s], spins [rad/s], masses [kg].
#pragma once
#include <array>
#include <cmath>

#include "crushbox/physics/crush_criterion.hpp"
#include "crushbox/types.hpp"

namespace crushbox {

// The kinematic state of a sphere, parent or child.
struct SphereState {
  Vec3 x = Vec3::Zero();  // centre [m]
  Vec3 v = Vec3::Zero();  // velocity [m/s]
  Vec3 w = Vec3::Zero();  // spin [rad/s]
  double r = 0.0;         // radius [m]
  double m = 0.0;         // physical mass [kg]
};

inline double child_radius_ratio() { return std::sqrt(6.0) - 2.0; }  // ρ/R = 0.44949
inline double child_offset_ratio() { return 3.0 - std::sqrt(6.0); }  // a/R = 0.55051
// Final child radius over parent radius, 4^(−1/3) = 0.62996 (4 children, volume conserved).
inline double fragment_radius_ratio() { return std::cbrt(0.25); }

// Final radius [m] of each of the four children of a parent of radius R [m].
inline double fragment_final_radius(double R) { return R * fragment_radius_ratio(); }

// Diameter [m] after g crushing generations of a particle of diameter d_original [m]:
// d·4^(−g/3) (5.0 → 3.15 → 1.98 → 1.25 → 0.79 mm). Computed with one pow, so g = 3 gives
// exactly d/4; repeated multiplication by fragment_radius_ratio() drifts by ulps instead
// (5 mm → 1.2500000000000002 mm after three), which matters when d_lim is exactly 1.25 mm.
inline double generation_diameter(double d_original, int g) { return d_original * std::pow(0.25, g / 3.0); }

// Unit vectors to the vertices of a regular tetrahedron inscribed in the unit sphere
// (alternate corners of the cube [−1, 1]³, scaled by 1/√3). Their sum is exactly zero,
// and Σ e_k e_kᵀ = (4/3)·I.
inline std::array<Vec3, 4> tetrahedron_vertices() {
  const double s = 1.0 / std::sqrt(3.0);
  return {Vec3(s, s, s), Vec3(s, -s, -s), Vec3(-s, s, -s), Vec3(-s, -s, s)};
}

// A uniformly distributed random rotation (Haar measure on SO(3)) from three uniforms in
// [0, 1] (Shoemake 1992, "Uniform random rotations"): the unit quaternion
//   (√(1−u1)·sin 2πu2, √(1−u1)·cos 2πu2, √u1·sin 2πu3, √u1·cos 2πu3)
// is uniform on the 3-sphere, and q and −q are the same rotation.
inline Mat3 uniform_rotation(double u1, double u2, double u3) {
  constexpr double two_pi = 6.283185307179586476925;
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(two_pi * u3),   // w
                             a * std::sin(two_pi * u2),   // x
                             a * std::cos(two_pi * u2),   // y
                             b * std::sin(two_pi * u3));  // z
  return q.normalized().toRotationMatrix();
}

// The fragment orientation of the parent with stable id `parent_id`, from its own streams
// 1–3 (independent of thread count and of the order in which particles crush).
inline Mat3 fragment_rotation(std::uint64_t seed, std::int64_t parent_id) {
  return uniform_rotation(counter_uniform(seed, parent_id, RandomStream::rotation_1),
                          counter_uniform(seed, parent_id, RandomStream::rotation_2),
                          counter_uniform(seed, parent_id, RandomStream::rotation_3));
}

// The four children of `parent`, born at radius (√6 − 2)·R, their centres at
// c + rotation·(a·e_k). Each has mass m/4 (exact: a power-of-two scaling, and four equal
// such terms add back to m exactly in any order), the parent's spin ω and the parent's
// rigid-body velocity at its centre, v + ω × (x_k − c). Consequences (test_fragment_geometry):
//  - linear momentum is conserved: Σ (m/4)(v + ω × r_k) = m v + (m/4) ω × Σ r_k, Σ r_k = 0;
//  - angular momentum about c is not: orbital Σ (m/4) r_k × (ω × r_k) = (2/3)·m·a²·ω plus
//    spins 4·(2/5)(m/4)ρ²·ω, against the parent's (2/5)·m·R²·ω, a ratio
//    (5/3)(a/R)² + (ρ/R)² = 35 − 14√6 = 0.70714 at birth (the same ratio for the
//    rotational kinetic energy). Inheriting the spin is docs/spec.md §2.3's rule; a child spin of
//    √6·ω would conserve it at birth.
inline std::array<SphereState, 4> apollonian_children(const SphereState& parent, const Mat3& rotation) {
  const double a = child_offset_ratio() * parent.r;
  const double rho = child_radius_ratio() * parent.r;
  const std::array<Vec3, 4> e = tetrahedron_vertices();
  std::array<SphereState, 4> out;
  for (int k = 0; k < 4; ++k) {
    const Vec3 offset = a * (rotation * e[k]);
    SphereState& c = out[k];
    c.x = parent.x + offset;
    c.v = parent.v + parent.w.cross(offset);
    c.w = parent.w;
    c.r = rho;
    c.m = 0.25 * parent.m;
  }
  return out;
}

// Ratio of the children's angular momentum about the parent centre (orbital + spin, at
// birth) to the parent's spin angular momentum (2/5)·m·R²·ω: 35 − 14√6 = 0.70714 [-],
// evaluated as 49/(35 + 14√6) to avoid the cancellation of 35 − 34.29.
inline double children_angular_momentum_ratio() { return 49.0 / (35.0 + 14.0 * std::sqrt(6.0)); }

// ---------------------------------------------------------------------------------------
// Growth schedule: child radius after k of n growth steps, from r0 = (√6 − 2)·R to
// r1 = R/4^(1/3).
//
// The siblings are born tangent; grown at once they would overlap by 0.36·R each and the
// contact springs would throw them apart. Ramping the radius over n steps lets them push
// apart (and into their neighbours) quasi-statically. The ramp is a smoothstep
//   r(k) = r0 + (r1 − r0)·S(k/n),  S(t) = 3t² − 2t³,
// whose rate is zero at both ends: the overlap (hence the spring force) starts and stops
// growing without a jump in its rate. For a contact of angular frequency Ω driven over a
// ramp of duration T, a linear ramp (rate jumps at both ends) leaves an oscillation of
// amplitude ~ Δ/(ΩT), a smoothstep (continuous rate) ~ Δ/(ΩT)², Δ the total overlap
// increase: far less ringing, i.e. less injected kinetic energy, for the same n. The peak
// rate is 1.5× the linear ramp's. `linear` is kept for sensitivity checks.
enum class GrowthRamp { smoothstep, linear };

inline double growth_fraction(long k, long n, GrowthRamp ramp = GrowthRamp::smoothstep) {
  if (n <= 0 || k >= n) return 1.0;
  if (k <= 0) return 0.0;
  const double t = static_cast<double>(k) / static_cast<double>(n);
  return ramp == GrowthRamp::linear ? t : t * t * (3.0 - 2.0 * t);
}

// Radius [m] after k of n growth steps; exactly r0 at k <= 0 and exactly r1 from k >= n.
inline double growth_radius(double r0, double r1, long k, long n, GrowthRamp ramp = GrowthRamp::smoothstep) {
  if (n <= 0 || k >= n) return r1;
  return r0 + (r1 - r0) * growth_fraction(k, n, ramp);
}

}  // namespace crushbox
