// The crush criterion of docs/spec.md §2.2: octahedral shear stress of a particle's average
// stress tensor, Weibull-distributed strength with a size effect, the crush decision, and the
// counter-based random numbers of the crushing model (strengths, fragment orientations).
// Plain functions of plain values: no particle system, no I/O, no generator state.
//
// Units: stress and strength [Pa], diameters [m].
// Sign convention: the engine's particle stress σ = (1/V_p)·Σ_c sym((x_c − x_p) ⊗ F_c) is
// negative in compression; q depends only on differences of principal stresses, so the
// sign convention does not matter here.
#pragma once
#include <Eigen/Eigenvalues>
#include <cassert>
#include <cmath>
#include <cstdint>

#include "crushbox/types.hpp"

namespace crushbox {

// ---------------------------------------------------------------------------------------
// Octahedral shear stress [paper, eq. 1]
//
//   q = ⅓·√((σ1−σ2)² + (σ2−σ3)² + (σ1−σ3)²) = √(2·J2/3),   J2 = ½ s:s, s = σ − ⅓ tr σ·I.
//
// Written in components, 9·q² = (σxx−σyy)² + (σyy−σzz)² + (σzz−σxx)²
//                              + 6·(σyz² + σxz² + σxy²),
// which is eq. 1 with the invariant Σ(σi−σj)² = 6·J2 expressed through the components.
// This form needs no eigen-decomposition and takes differences of the diagonal directly
// (no subtraction of the mean stress), so it stays accurate relative to the deviator even
// when the stress is nearly isotropic (|s| ≪ |σ|), where the eigenvalue route loses
// digits (eigenvalues carry an absolute error ~ ε·|σ|).
inline double octahedral_shear_stress(const Sym3& s) {
  const double a = s.xx - s.yy, b = s.yy - s.zz, c = s.zz - s.xx;
  const double off = s.yz * s.yz + s.xz * s.xz + s.xy * s.xy;
  return std::sqrt(a * a + b * b + c * c + 6.0 * off) / 3.0;
}

// Second invariant of the deviator J2 = ½ s:s [Pa²] (q = √(2·J2/3)).
inline double deviatoric_j2(const Sym3& s) {
  const double a = s.xx - s.yy, b = s.yy - s.zz, c = s.zz - s.xx;
  return (a * a + b * b + c * c) / 6.0 + s.yz * s.yz + s.xz * s.xz + s.xy * s.xy;
}

// Mean stress ⅓·tr σ [Pa] (negative in compression in the engine's convention).
inline double mean_stress(const Sym3& s) { return (s.xx + s.yy + s.zz) / 3.0; }

// Principal stresses, ascending [Pa] (most compressive first in the engine's convention).
// For checks and diagnostics; the criterion itself uses octahedral_shear_stress.
inline Vec3 principal_stresses(const Sym3& s) {
  Eigen::SelfAdjointEigenSolver<Mat3> eig(s.matrix(), Eigen::EigenvaluesOnly);
  return eig.eigenvalues();
}

// Eq. 1 exactly as printed, from the three principal stresses [Pa].
inline double octahedral_shear_stress_principal(const Vec3& p) {
  const double a = p[0] - p[1], b = p[1] - p[2], c = p[0] - p[2];
  return std::sqrt(a * a + b * b + c * c) / 3.0;
}

// ---------------------------------------------------------------------------------------
// Weibull strength [paper, eqs. 2–3, with the spread of docs/spec.md §2.2]
//
//   q_lim = q0·(d/d0)^(−3/m)·(−ln U)^(1/m),   U uniform on (0, 1].
//
// Then P(q_lim > q) = P(−ln U > (d/d0)³·(q/q0)^m) = exp(−(d/d0)³·(q/q0)^m): the survival
// probability of a particle of size d under stress q (a Weibull law with the volume
// scaling (d/d0)³). q0 is the stress that a fraction 1/e ≈ 37 % of d0-sized particles
// survive. `deterministic` sets U = 1/e, i.e. q_lim = q0·(d/d0)^(−3/m) (eq. 2 read
// literally, every particle of a size equally strong).
struct StrengthParams {
  double q0 = 5.5e6;      // characteristic strength [Pa] (paper's strongest group; configs set it)
  double m = 3.3;         // Weibull modulus [-]
  double d0 = 3.0e-3;     // reference diameter [m]
  bool deterministic = false;
};

// Size factor f(d) = (d/d0)^(−3/m) [-] (eq. 3).
inline double strength_size_factor(const StrengthParams& p, double d) { return std::pow(d / p.d0, -3.0 / p.m); }

// Strength q_lim [Pa] of a particle of diameter d [m] given its uniform variate u in (0, 1]
// (the caller owns the generator: see strength_uniform). u = 1 gives q_lim = 0 (such a
// particle crushes at the first check); with strength_uniform that has probability 2^−53.
inline double weibull_strength(const StrengthParams& p, double d, double u) {
  assert(u > 0.0 && u <= 1.0);
  const double f = strength_size_factor(p, d);
  if (p.deterministic) return p.q0 * f;
  return p.q0 * f * std::pow(-std::log(u), 1.0 / p.m);
}

// Probability [-] that a particle of diameter d [m] survives stress q [Pa]:
// exp(−(d/d0)³·(q/q0)^m); in the deterministic option a step (1 below q0·f(d), 0 from it),
// consistent with should_crush's q ≥ q_lim.
inline double survival_probability(const StrengthParams& p, double d, double q) {
  if (p.deterministic) return q < p.q0 * strength_size_factor(p, d) ? 1.0 : 0.0;
  const double s = d / p.d0;
  return std::exp(-(s * s * s) * std::pow(q / p.q0, p.m));
}

// The crush decision of docs/spec.md §2.2: q ≥ q_lim and d > d_lim [Pa, Pa, m, m].
inline bool should_crush(double q, double q_lim, double d, double d_lim) { return q >= q_lim && d > d_lim; }

// ---------------------------------------------------------------------------------------
// Counter-based random numbers
//
// Every random number of the crushing model is a pure function of (seed, particle id,
// stream): the 64-bit word is SplitMix64's output function applied to a Weyl sequence
// position, key(seed) + counter·γ with counter = 4·id + stream, key(seed) = mix(seed).
// That is exactly the SplitMix64 stream started at key(seed), read at position `counter`
// instead of in sequence. Why counter-based rather than one shared sequential generator:
//  - a particle's strength does not depend on how many draws were made before it, so it
//    is the same for 1 or 2 threads, for any order in which particles crush in a step,
//    and for fragments born at any time (a child draws with its own stable id);
//  - there is no generator state: a run restarted from a saved state reproduces the same
//    strengths and orientations without checkpointing anything but the seed;
//  - for a fixed seed, (id, stream) -> word is a bijection (multiplication by the odd γ,
//    addition and the mix are all invertible mod 2^64), so no two draws share a word.
// Streams: 0 = the particle's strength, 1–3 = the orientation of its fragments when it
// crushes (a particle crushes at most once: it is then removed).
enum class RandomStream : std::uint32_t { strength = 0, rotation_1 = 1, rotation_2 = 2, rotation_3 = 3 };

// SplitMix64 output function (Steele, Lea & Flood 2014; constants of Stafford's Mix13).
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

constexpr std::uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ULL;  // odd: 2^64 / golden ratio

// The 64-bit word for (seed, id, stream); id in [0, 2^62).
constexpr std::uint64_t counter_word(std::uint64_t seed, std::int64_t id, RandomStream stream) {
  const std::uint64_t counter = (static_cast<std::uint64_t>(id) << 2) | static_cast<std::uint64_t>(stream);
  return splitmix64_mix(splitmix64_mix(seed) + counter * kSplitMixGamma);
}

// Maps a 64-bit word to (0, 1]: the top 53 bits k give (k + 1)·2^−53, exactly
// representable, never 0 (smallest 2^−53), 1 when all bits are set.
constexpr double unit_interval_open0(std::uint64_t word) {
  return static_cast<double>((word >> 11) + 1) * 0x1.0p-53;
}

// Uniform variate in (0, 1] for (seed, id, stream).
inline double counter_uniform(std::uint64_t seed, std::int64_t id, RandomStream stream) {
  assert(id >= 0 && id < (std::int64_t{1} << 62));
  return unit_interval_open0(counter_word(seed, id, stream));
}

// The uniform U of the particle with stable id `particle_id` for weibull_strength.
inline double strength_uniform(std::uint64_t seed, std::int64_t particle_id) {
  return counter_uniform(seed, particle_id, RandomStream::strength);
}

// Strength [Pa] of particle `particle_id` of diameter d [m] (a child draws at its own size).
inline double particle_strength(const StrengthParams& p, std::uint64_t seed, std::int64_t particle_id, double d) {
  return weibull_strength(p, d, strength_uniform(seed, particle_id));
}

}  // namespace crushbox
