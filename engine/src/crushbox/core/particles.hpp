// Particle storage: structure of arrays, one std::vector per field, indexed 0..size()-1.
// Ids are stable and never reused; index_of() maps an id to its current slot.
// Removal is swap-and-pop (the last particle takes the removed slot), so indices are
// not stable: anything that must survive (contact history) is keyed by id.
#pragma once
#include <cassert>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "crushbox/types.hpp"

namespace crushbox {

struct ParticleInit {
  Vec3 position = Vec3::Zero();  // [m]
  Vec3 velocity = Vec3::Zero();  // [m/s]
  Vec3 spin = Vec3::Zero();      // angular velocity [rad/s]
  double radius = 0.0;           // [m]
  double density = 2650.0;       // true density [kg/m³]
  bool fixed = false;            // fixed particles neither move nor rotate
  ParticleId parent = -1;        // -1 for an original particle
  int generation = 0;            // 0 = original
  // Inertial-mass scaling factor (>= 1): the integrator divides by scale·m. Reported
  // masses and gravity stay physical. 1 = off.
  double mass_scale = 1.0;
  // Physical mass [kg] if > 0 (fragments: exactly a quarter of the parent's, which
  // density·V at the grown radius gives only to rounding), else density·V(radius).
  double mass = 0.0;
};

class Particles {
 public:
  std::size_t size() const { return id.size(); }

  // Appends a particle with a fresh id and returns that id.
  ParticleId add(const ParticleInit& p);
  // Appends a particle with a given id (for restoring a saved state); the id must be new.
  void add_with_id(ParticleId pid, const ParticleInit& p);
  // Swap-and-pop removal by id.
  void remove(ParticleId pid);
  // Puts a new particle (fresh id, returned) into the slot of live particle `old`, which
  // is removed: no other particle changes slot (crushing keeps the neighbour list valid).
  ParticleId replace(ParticleId old, const ParticleInit& p);

  // Index of a live id, or -1.
  std::int64_t index_of(ParticleId pid) const {
    if (pid < 0 || pid >= static_cast<ParticleId>(slot_.size()) || slot_[pid] < 0) return -1;
    return slot_[pid];
  }
  ParticleId next_id() const { return static_cast<ParticleId>(slot_.size()); }

  // Changes the radius of slot k (a growing fragment), keeping its mass: the inverse
  // inertia follows the new radius. The neighbour list sees the growth by itself.
  void set_radius(std::size_t k, double radius);

  // Reorders all fields by a permutation: new slot k holds old slot order[k].
  void permute(const std::vector<std::uint32_t>& order);

  // ---- fields (public: the kernels read them flat) ----
  std::vector<ParticleId> id;
  std::vector<ParticleId> parent;
  std::vector<std::int32_t> generation;
  std::vector<Vec3> x;       // position [m]
  std::vector<Vec3> v;       // velocity [m/s] (at the half step in the leapfrog)
  std::vector<Vec3> w;       // angular velocity [rad/s]
  std::vector<Vec3> f;       // contact force, last step [N]
  std::vector<Vec3> t;       // contact torque, last step [N·m]
  std::vector<Sym3> stress;  // average stress (1/V)·Σ sym((x_c − x_p) ⊗ F), last step [Pa]
  std::vector<double> r;     // radius [m]
  std::vector<double> m;     // physical mass [kg]
  std::vector<double> inv_m;   // 1 / (mass_scale·m) for the integrator [1/kg]; 0 if fixed
  std::vector<double> inv_i;   // 1 / (mass_scale·2/5·m·r²) [1/(kg·m²)]; 0 if fixed
  std::vector<double> mass_scale;
  std::vector<std::uint8_t> fixed;

 private:
  void set_slot(std::size_t k, ParticleId pid, const ParticleInit& p);
  std::vector<std::int64_t> slot_;  // id -> index; -1 never used, -2 removed
};

inline double sphere_volume(double r) { return 4.0 / 3.0 * 3.14159265358979323846 * r * r * r; }

// Kinetic energy ½ m v² + ½ (2/5 m r²) ω² of a solid sphere with physical mass m [kg],
// radius r [m], velocity v [m/s], spin ω [rad/s] [J].
inline double sphere_kinetic_energy(double m, double r, const Vec3& v, const Vec3& w) {
  return 0.5 * m * v.squaredNorm() + 0.5 * 0.4 * m * r * r * w.squaredNorm();
}

}  // namespace crushbox
