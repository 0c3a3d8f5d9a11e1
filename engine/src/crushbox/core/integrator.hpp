// The leapfrog (central difference) integrator with PFC local damping: velocities at half
// steps, v(t + dt/2) from the forces at x(t), then x(t + dt); the walls move with their
// velocities. It owns the damping work of the last step.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "crushbox/core/particles.hpp"
#include "crushbox/core/wall.hpp"

namespace crushbox {

// The frame in which local damping measures velocity. Local damping F_d = −α·|F_k|·sign(v_k)
// brakes anything that moves, including an assembly translating in equilibrium; in a split
// box the upper half translates with its walls.
// - absolute: PFC's form, velocities and spins as they are.
// - box_halves: a particle whose centre is above z_split is damped on v − v_above, one below
//   on v − v_below (the rest frames of the two box halves); spins as they are. Inside the
//   shear band, whose grains move between the halves' velocities, this brakes the shearing.
// - layers: damped on v − v̄ and ω − ω̄ of its horizontal layer (thickness dz from z0): the
//   streaming velocity and spin measured from the particles themselves (measure_layers), so
//   that the mean flow of the band, wherever it forms, is not braked; only the fluctuations
//   about it are (profile-unbiased, as thermostats of sheared molecular systems are).
struct DampingFrame {
  enum class Kind { absolute, box_halves, layers };
  Kind kind = Kind::absolute;
  double z_split = 0.0;              // box_halves [m]
  Vec3 v_below = Vec3::Zero();       // box_halves [m/s]
  Vec3 v_above = Vec3::Zero();       // box_halves [m/s]
  double z0 = 0.0;                   // layers: bottom of layer 0 [m]
  double dz = 0.0;                   // layers: thickness [m]
  std::vector<Vec3> v_layer;         // layers: mass-weighted mean velocity [m/s]
  std::vector<Vec3> w_layer;         // layers: inertia-weighted mean spin [rad/s]
  static constexpr std::size_t kMaxLayers = 4096;

  std::size_t layer_of(double z) const {  // after measure_layers
    const double k = std::floor((z - z0) / dz);
    if (!(k > 0.0)) return 0;  // below z0, and NaN
    return std::min(static_cast<std::size_t>(k), v_layer.size() - 1);
  }
  Vec3 reference(const Vec3& x) const {
    switch (kind) {
      case Kind::box_halves: return x.z() > z_split ? v_above : v_below;
      case Kind::layers: return v_layer[layer_of(x.z())];
      default: return Vec3::Zero();
    }
  }
  Vec3 spin_reference(const Vec3& x) const {
    return kind == Kind::layers ? w_layer[layer_of(x.z())] : Vec3::Zero();
  }
  // layers: v̄ and ω̄ of each layer from the free particles, summed in index order (the same
  // bytes on any thread count); the layers cover the particles' extent in z, at most kMaxLayers.
  void measure_layers(const Particles& P);
};

class Integrator {
 public:
  // One step of length dt [s] on the particles' forces and torques, with gravity g [m/s²]
  // on the physical masses and local damping α [-] in `frame`; fixed particles stay.
  // Slots with zone[k] != 0 are damped with zone_alpha instead (`zone` empty: none).
  void step(Particles& P, std::vector<Wall>& walls, double dt, const Vec3& gravity, double alpha,
            const DampingFrame& frame, bool parallel, const std::vector<std::uint8_t>& zone = {},
            double zone_alpha = 0.0);
  // Work done by local damping in the last step [J] (Simulation::last_damping_work).
  double damping_work() const { return damping_work_; }

 private:
  double damping_work_ = 0.0;      // [J], last step
  std::vector<double> damping_w_;  // [J] per particle, summed in index order (determinism)
};

}  // namespace crushbox
