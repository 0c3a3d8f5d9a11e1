// Fragment replacement in a running simulation (docs/spec.md §2.2–2.3), class Fragmentation:
// the crush check on each particle's average stress, the replacement of a crushed parent by
// its four Apollonian children, the radius growth of the children and the energy bookkeeping
// of every crush. The formulas live in physics/crush_criterion.hpp (when a particle crushes)
// and physics/fragment_geometry.hpp (what it becomes); this file applies them to a
// Simulation. No I/O (io/shear_state.cpp saves and restores the state below).
//
// Order inside crush_and_grow(), called once before each step:
//   1. crush check (every check_every steps) on the stress of the last step, for every
//      particle that is not growing: q ≥ q_lim and d > d_lim. The crushing parents are
//      replaced in increasing id order, each by its children in tetrahedron-vertex order,
//      so child ids do not depend on thread count or storage order.
//   2. growth of the children born earlier: radius r(j) of the smoothstep ramp after j
//      growth steps (physics/fragment_geometry.hpp). A child advances one growth step per
//      step only while its mean stress −tr σ/3 is at most growth_stress_limit: in a jammed
//      packing the siblings' growth must push the neighbours aside, and a ramp that runs
//      ahead of that rearrangement builds overlaps (forces ~ kn·δ) until the packing
//      explodes. Paused, the child waits for the packing to relax or the shear to open
//      room. A child that reaches its final radius becomes eligible for the crush check
//      from the next call on, whose stress was computed at that radius.
// Units: SI throughout ([m], [kg], [Pa], [J]).
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "crushbox/core/simulation.hpp"
#include "crushbox/physics/crush_criterion.hpp"
#include "crushbox/physics/fragment_geometry.hpp"

namespace crushbox {

struct CrushParams {
  StrengthParams strength;              // q0 [Pa], m, d0 [m], deterministic
  double d_lim = 1.0e-3;                // no crushing at d ≤ d_lim [m]
  std::int64_t check_every = 1;         // steps between crush checks
  // Steps of the children's radius ramp. Configured as a duration (crushing.growth_ms) and
  // turned into steps at the shear stage's dt by shear::growth_steps_for (begin_shear).
  std::int64_t growth_steps = 100000;
  double growth_stress_limit = 1e300;   // a child grows only while its mean stress ≤ this [Pa]
  GrowthRamp ramp = GrowthRamp::smoothstep;
  // Each child keeps its parent's inertial mass (mass_scale × 4): the original particles
  // keep setting the time step; gravity and reported masses stay physical.
  bool inertial_mass_scaling = true;
  std::uint64_t seed = 1;               // strengths and fragment orientations
};

// One crush, as written to the crush-event table. The energy fields are filled in while
// the children grow and are final once `growing` is false.
struct CrushEvent {
  std::int64_t step = 0;            // step count when the parent was replaced
  double displacement = 0.0;        // shear displacement then [m]
  ParticleId parent = -1;
  std::array<ParticleId, 4> children{-1, -1, -1, -1};
  Vec3 position = Vec3::Zero();     // parent centre [m]
  double diameter = 0.0;            // parent diameter [m]
  double q = 0.0, q_lim = 0.0;      // octahedral shear stress and strength [Pa]
  std::int32_t generation = 0;      // of the parent (0 = original)
  double ke_parent = 0.0;           // parent kinetic energy before the crush [J]
  double ke_birth = 0.0;            // children's kinetic energy at birth [J] (< ke_parent:
                                    // the spin rule keeps 70.7 % of the rotational part)
  double growth_work = 0.0;         // Σ over growth steps of Δr · Σ_contacts F_n [J]
  double ke_injected = 0.0;         // largest rise of the children's kinetic energy above
                                    // ke_birth during their growth [J]
  double max_overlap_ratio = 0.0;   // largest overlap / child radius of any child contact,
                                    // sampled on the recorded steps of the growth [-]
  std::int32_t growing = 0;         // children still growing
};

// A child whose radius is being ramped up.
struct GrowingChild {
  ParticleId id = -1;
  std::int64_t progress = 0;        // growth steps done (of CrushParams::growth_steps)
  double r0 = 0.0, r1 = 0.0;        // birth and final radius [m]
  std::int64_t event = -1;          // index into Fragmentation::events
};

class Fragmentation {
 public:
  CrushParams params;
  std::vector<CrushEvent> events;
  std::vector<GrowingChild> growing;  // in birth order

  // Strength of every live particle from its id and (final) size; call once the particles
  // and `growing` are set (a new run, or a restored state).
  void init(const Particles& P);

  // Strength q_lim [Pa] of a live particle (at its final size).
  double strength(ParticleId id) const { return strength_[static_cast<std::size_t>(id)]; }
  bool is_growing(ParticleId id) const {
    return static_cast<std::size_t>(id) < growing_event_.size() && growing_event_[id] >= 0;
  }

  // Crush check and growth before the next step (see the file comment). `displacement`
  // [m] is stored with new events. Returns the number of parents crushed.
  int crush_and_grow(Simulation& sim, double displacement);

  // After a step that kept contact records: sample the children's largest overlap.
  void sample_overlaps(const Simulation& sim);

  // Children still growing, and the volume they still lack [m³] (Σ V(r1) − V(r)).
  double missing_volume(const Particles& P) const;

  // Crush events by generation of the parent (0..3; later generations counted in 3).
  std::array<std::int64_t, 4> counts_by_generation() const;

 private:
  void crush(Simulation& sim, std::size_t k, double q, double displacement);
  void grow(Simulation& sim);
  void set_strength(ParticleId id, double diameter);

  std::vector<double> strength_;           // by id [Pa]
  std::vector<std::int64_t> growing_event_;  // by id: the event of a growing child, else −1
  void set_growing(ParticleId id, std::int64_t event);
};

}  // namespace crushbox
