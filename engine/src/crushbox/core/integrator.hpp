// The leapfrog (central difference) integrator with PFC local damping: velocities at half
// steps, v(t + dt/2) from the forces at x(t), then x(t + dt); the walls move with their
// velocities. It owns the damping work of the last step.
#pragma once
#include <vector>

#include "crushbox/core/particles.hpp"
#include "crushbox/core/wall.hpp"

namespace crushbox {

// The frame in which local damping measures velocity. Local damping F_d = −α·|F_k|·sign(v_k)
// brakes anything that moves, including an assembly translating in equilibrium; in a split
// box the upper half translates with its walls. With `split` on, a particle whose centre is
// above z_split is damped on v − v_above, one below on v − v_below (the rest frames of the
// two box halves); spins are damped as usual. Off: absolute velocities (PFC).
struct DampingFrame {
  bool split = false;
  double z_split = 0.0;              // [m]
  Vec3 v_below = Vec3::Zero();       // [m/s]
  Vec3 v_above = Vec3::Zero();       // [m/s]
  Vec3 reference(const Vec3& x) const { return !split ? Vec3::Zero() : (x.z() > z_split ? v_above : v_below); }
};

class Integrator {
 public:
  // One step of length dt [s] on the particles' forces and torques, with gravity g [m/s²]
  // on the physical masses and local damping α [-] in `frame`; fixed particles stay.
  void step(Particles& P, std::vector<Wall>& walls, double dt, const Vec3& gravity, double alpha,
            const DampingFrame& frame, bool parallel);
  // Work done by local damping in the last step [J] (Simulation::last_damping_work).
  double damping_work() const { return damping_work_; }

 private:
  double damping_work_ = 0.0;      // [J], last step
  std::vector<double> damping_w_;  // [J] per particle, summed in index order (determinism)
};

}  // namespace crushbox
