// The contact law of SPEC §2.1 (PFC "rolling resistance linear" / Iwashita–Oda), as one
// small evaluator in the style of LAMMPS pair granular: a normal part, a tangential part
// and a rolling part, each a plain function of the contact kinematics and its own
// history. No particle system, no I/O: testable on its own.
//
// Conventions for a contact between body i and body j (j may be a wall):
//   n       unit normal pointing from i to j
//   overlap δ > 0 when touching [m]
//   v_rel   velocity of j's material point minus i's, at the contact point [m/s]
//   w_rel   angular velocity of j minus i [rad/s]
//   history and results are the force and moment acting ON i; j gets the opposite.
#pragma once
#include <algorithm>
#include <cmath>

#include "crushbox/types.hpp"

namespace crushbox {

struct ContactParams {
  double kn = 5.5e8;         // normal stiffness [N/m]
  double ks = 5.5e8;         // shear stiffness [N/m]
  double mu = 0.5;           // sliding friction coefficient [-]
  double mu_roll = 0.1;      // rolling friction coefficient [-]
  double beta_n = 0.0;       // normal dashpot, fraction of critical damping [-]
  double beta_s = 0.0;       // shear dashpot, fraction of critical damping [-]
  bool rolling = true;       // rolling-resistance moment on/off
};

// Per-contact memory: the incremental springs.
struct ContactHistory {
  Vec3 shear_force = Vec3::Zero();     // elastic shear spring force on i [N]
  Vec3 rolling_moment = Vec3::Zero();  // elastic rolling moment on i [N·m]
};

struct ContactKinematics {
  Vec3 n;           // unit normal i -> j
  double overlap;   // δ [m], > 0
  Vec3 v_rel;       // [m/s]
  Vec3 w_rel;       // [rad/s]
  double m_eff;     // m_i m_j / (m_i + m_j), or m_i at a wall [kg]
  double r_eff;     // R̄ = R_i R_j / (R_i + R_j), or R_i at a wall [m]
};

struct ContactResult {
  Vec3 force = Vec3::Zero();   // total force on i [N] (normal + tangential)
  Vec3 moment = Vec3::Zero();  // rolling-resistance moment on i [N·m] (not the lever-arm torque)
  double fn = 0.0;             // normal force magnitude, >= 0 [N]
  Vec3 ft = Vec3::Zero();      // tangential force on i [N]
};

// Keeps the magnitude of a stored spring vector but removes its component along n,
// so the spring follows the contact plane as the contact rotates.
inline void rotate_into_plane(Vec3& s, const Vec3& n) {
  const double before2 = s.squaredNorm();
  if (before2 == 0.0) return;
  s -= s.dot(n) * n;
  const double after2 = s.squaredNorm();
  if (after2 > 0.0) s *= std::sqrt(before2 / after2);
}

// Normal part: linear spring kn·δ plus optional dashpot 2β√(m* kn)·(closing speed).
// The total is clipped at zero: a contact never pulls (no tension).
// Returns the normal force magnitude on i (pushing i along −n); fn_spring gets kn·δ.
inline double normal_force(const ContactParams& p, const ContactKinematics& k, double& fn_spring) {
  fn_spring = p.kn * k.overlap;
  double fn = fn_spring;
  if (p.beta_n > 0.0) {
    const double vn = k.v_rel.dot(k.n);  // > 0 separating
    fn -= 2.0 * p.beta_n * std::sqrt(k.m_eff * p.kn) * vn;
  }
  return fn > 0.0 ? fn : 0.0;
}

// Tangential part: incremental spring Fs += ks·v_t·dt (rotated into the current plane
// first), Coulomb cap |Fs| <= μ·kn·δ. The optional shear dashpot acts only while the
// contact sticks (PFC convention: no dashpot force in gross sliding).
inline Vec3 tangential_force(const ContactParams& p, const ContactKinematics& k, double fn_spring,
                             double dt, Vec3& spring) {
  const Vec3 vt = k.v_rel - k.v_rel.dot(k.n) * k.n;
  rotate_into_plane(spring, k.n);
  spring += (p.ks * dt) * vt;
  const double cap = p.mu * fn_spring;
  const double s2 = spring.squaredNorm();
  if (s2 > cap * cap) {
    spring *= cap / std::sqrt(s2);
    return spring;
  }
  if (p.beta_s > 0.0) return spring + 2.0 * p.beta_s * std::sqrt(k.m_eff * p.ks) * vt;
  return spring;
}

// Rolling part (Iwashita–Oda): Mr += kr·ω_bend·dt with kr = ks·R̄², ω_bend the part of
// the relative angular velocity normal to n (twist is free); cap |Mr| <= μr·R̄·kn·δ.
inline Vec3 rolling_moment(const ContactParams& p, const ContactKinematics& k, double fn_spring,
                           double dt, Vec3& spring) {
  const Vec3 wb = k.w_rel - k.w_rel.dot(k.n) * k.n;
  rotate_into_plane(spring, k.n);
  spring += (p.ks * k.r_eff * k.r_eff * dt) * wb;
  const double cap = p.mu_roll * k.r_eff * fn_spring;
  const double s2 = spring.squaredNorm();
  if (s2 > cap * cap) spring *= cap / std::sqrt(s2);
  return spring;
}

// The whole law for one touching contact; updates the history in place.
inline ContactResult evaluate_contact(const ContactParams& p, const ContactKinematics& k, double dt,
                                      ContactHistory& h) {
  ContactResult r;
  double fn_spring;
  r.fn = normal_force(p, k, fn_spring);
  r.ft = tangential_force(p, k, fn_spring, dt, h.shear_force);
  r.force = r.ft - r.fn * k.n;
  if (p.rolling) r.moment = rolling_moment(p, k, fn_spring, dt, h.rolling_moment);
  return r;
}

// Critical time step of the central-difference scheme for one body of mass m and radius
// r on a single contact spring: translational sqrt(m/kn) and rotational sqrt(I/k_rot)
// with I = 2/5 m r² and k_rot = ks·r² + kr (the shear spring's lever arm plus rolling).
inline double critical_time_step(const ContactParams& p, double m, double r) {
  const double t_trans = std::sqrt(m / std::max(p.kn, p.ks));
  const double inertia = 0.4 * m * r * r;
  const double k_rot = p.ks * r * r + (p.rolling ? p.ks * r * r : 0.0);
  const double t_rot = std::sqrt(inertia / k_rot);
  return std::min(t_trans, t_rot);
}

// Effective mass and radius of a pair (a wall is the limit m_j, R_j -> infinity).
inline double effective(double a, double b) { return a * b / (a + b); }

}  // namespace crushbox
