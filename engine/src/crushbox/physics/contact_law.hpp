// The contact law of docs/spec.md §2.1 (PFC "rolling resistance linear" / Iwashita–Oda), as one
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

#include "crushbox/physics/lane3.hpp"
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
  Lane3 shear_force = Lane3::Zero();     // elastic shear spring force on i [N]
  Lane3 rolling_moment = Lane3::Zero();  // elastic rolling moment on i [N·m]
};

struct ContactKinematics {
  Lane3 n;          // unit normal i -> j
  double overlap;   // δ [m], > 0
  Lane3 v_rel;      // [m/s]
  Lane3 w_rel;      // [rad/s]
  double m_eff;     // m_i m_j / (m_i + m_j), or m_i at a wall [kg]
  double r_eff;     // R̄ = R_i R_j / (R_i + R_j), or R_i at a wall [m]
};

struct ContactResult {
  Lane3 force = Lane3::Zero();   // total force on i [N] (normal + tangential)
  Lane3 moment = Lane3::Zero();  // rolling-resistance moment on i [N·m] (not the lever-arm torque)
  double fn = 0.0;             // normal force magnitude, >= 0 [N]
  Lane3 ft = Lane3::Zero();      // tangential force on i [N]
};

#define CRUSHBOX_INLINE inline __attribute__((always_inline))

// The functions below are written without branches (selects only) so that the engine's
// flat pair loop vectorises; every value is computed exactly as a branchy version would.

// Keeps the magnitude of a stored spring vector but removes its component along n,
// so the spring follows the contact plane as the contact rotates. The rescale factor
// 1/√(1−ε), ε = (s·n)²/|s|², is taken from its series when ε < 1e-6: the truncation
// error (< 0.32 ε³ < 1e-18) is below double round-off.
CRUSHBOX_INLINE void rotate_into_plane(Lane3& s, const Lane3& n) {
  const double before2 = s.squaredNorm();
  const double sn = s.dot(n);
  s -= sn * n;
  const double eps = before2 > 0.0 ? sn * sn / before2 : 0.0;
  const double exact = 1.0 / std::sqrt(std::max(1.0 - eps, 1e-300));
  const double series = 1.0 + eps * (0.5 + 0.375 * eps);
  s *= eps < 1e-6 ? series : exact;
}

// Scales a spring vector back onto its limit |s| <= cap; returns true if it was capped.
CRUSHBOX_INLINE bool cap_magnitude(Lane3& s, double cap) {
  const double s2 = s.squaredNorm();
  const bool over = s2 > cap * cap;
  const double scale = over ? cap / std::sqrt(s2) : 1.0;
  s *= scale;
  return over;
}

// Viscous dashpot coefficient for a fraction β of critical damping: 2β√(m*·k) [N·s/m].
CRUSHBOX_INLINE double dashpot_coefficient(double beta, double m_eff, double k) {
  return beta > 0.0 ? 2.0 * beta * std::sqrt(m_eff * k) : 0.0;
}

// Normal part: linear spring kn·δ plus optional dashpot c_n·(closing speed).
// The total is clipped at zero: a contact never pulls (no tension).
// Returns the normal force magnitude on i (pushing i along −n); fn_spring gets kn·δ.
CRUSHBOX_INLINE double normal_force(const ContactParams& p, const ContactKinematics& k, double damp_n,
                                    double& fn_spring) {
  fn_spring = p.kn * k.overlap;
  const double vn = k.v_rel.dot(k.n);  // > 0 separating
  const double fn = fn_spring - damp_n * vn;
  return fn > 0.0 ? fn : 0.0;
}

// Tangential part: incremental spring Fs += ks·v_t·dt (rotated into the current plane
// first), Coulomb cap |Fs| <= μ·kn·δ. The cap is on the linear normal force kn·δ, not on
// the total with the normal dashpot (PFC linear/rrlinear convention): the dashpot does not
// press the surfaces together, and a cap following it would vary with the closing speed
// and vanish where an opening contact clips F_n. So with β_n > 0, |F_t| may exceed μ·|F_n|
// (docs/scene.md). The optional shear dashpot c_s·v_t acts only while the contact sticks
// (PFC convention: no dashpot force in gross sliding).
CRUSHBOX_INLINE Lane3 tangential_force(const ContactParams& p, const ContactKinematics& k, double fn_spring,
                                      double damp_s, double dt, Lane3& spring) {
  const Lane3 vt = k.v_rel - k.v_rel.dot(k.n) * k.n;
  rotate_into_plane(spring, k.n);
  spring += (p.ks * dt) * vt;
  const bool sliding = cap_magnitude(spring, p.mu * fn_spring);
  return spring + (sliding ? 0.0 : damp_s) * vt;
}

// Rolling part (Iwashita–Oda): Mr += kr·ω_bend·dt with kr = ks·R̄², ω_bend the part of
// the relative angular velocity normal to n (twist is free); cap |Mr| <= μr·R̄·kn·δ, on the
// spring force kn·δ for the reason given at tangential_force.
CRUSHBOX_INLINE Lane3 rolling_moment(const ContactParams& p, const ContactKinematics& k, double fn_spring,
                                    double dt, Lane3& spring) {
  const Lane3 wb = k.w_rel - k.w_rel.dot(k.n) * k.n;
  rotate_into_plane(spring, k.n);
  spring += (p.ks * k.r_eff * k.r_eff * dt) * wb;
  cap_magnitude(spring, p.mu_roll * k.r_eff * fn_spring);
  return spring;
}

// The whole law for one touching contact with the pair's dashpot coefficients already
// known (the engine caches them per pair); updates the history in place.
CRUSHBOX_INLINE ContactResult evaluate_contact(const ContactParams& p, const ContactKinematics& k,
                                               double damp_n, double damp_s, double dt, ContactHistory& h) {
  ContactResult r;
  double fn_spring;
  r.fn = normal_force(p, k, damp_n, fn_spring);
  r.ft = tangential_force(p, k, fn_spring, damp_s, dt, h.shear_force);
  r.force = r.ft - r.fn * k.n;
  // rolling off: the moment and its spring stay zero (μr = 0 caps them at zero)
  ContactParams q = p;
  q.mu_roll = p.rolling ? p.mu_roll : 0.0;
  r.moment = rolling_moment(q, k, fn_spring, dt, h.rolling_moment);
  return r;
}

// The whole law for one touching contact; updates the history in place.
inline ContactResult evaluate_contact(const ContactParams& p, const ContactKinematics& k, double dt,
                                      ContactHistory& h) {
  return evaluate_contact(p, k, dashpot_coefficient(p.beta_n, k.m_eff, p.kn),
                          dashpot_coefficient(p.beta_s, k.m_eff, p.ks), dt, h);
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
