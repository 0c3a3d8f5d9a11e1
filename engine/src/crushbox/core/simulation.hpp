// The time-step loop, composed of the parts that own the step's state: the neighbour list
// (cell grid + Verlet skin, patched after crushes), the contact-history archive by id, the
// pair force pass, the wall contacts (inside the per-particle gather) and the leapfrog
// integrator with PFC local damping. Simulation keeps the clock and the particles, walls,
// domain and parameters, and decides when the list is rebuilt or patched.
//
// Determinism: the pairs are cut into slabs of the storage that touch only the next slab;
// even slabs run in parallel, then odd ones, so every particle receives its sums in list
// order. No floating-point atomics, no thread-dependent reductions: the same input gives
// the same bytes on any thread count (docs/ARCHITECTURE.md, "Determinism").
#pragma once
#include <cstdint>
#include <vector>

#include "crushbox/core/contact_archive.hpp"
#include "crushbox/core/domain.hpp"
#include "crushbox/core/integrator.hpp"
#include "crushbox/core/neighbour_list.hpp"
#include "crushbox/core/pair_forces.hpp"
#include "crushbox/core/particles.hpp"
#include "crushbox/core/wall.hpp"
#include "crushbox/core/wall_contacts.hpp"
#include "crushbox/physics/contact_law.hpp"

namespace crushbox {

struct SimulationParams {
  ContactParams contact;          // particle–particle (walls use kn, ks, dashpots from here,
                                  // friction and rolling friction from the wall)
  Vec3 gravity = Vec3::Zero();    // [m/s²]
  double local_damping = 0.0;     // PFC local damping α [-], applied to forces and moments
  DampingFrame damping_frame;     // velocities local damping is measured against
  // The damping zone: the seed particles (ids; crushing: the growing children) and the
  // particles listed as their neighbours are damped with zone_damping instead of
  // local_damping, so that the energy a growth releases is taken where it is released.
  double zone_damping = 0.0;            // α [-] in the zone
  std::vector<ParticleId> zone_seeds;   // ids; empty: no zone
  double dt = 0.0;                // time step [s]
  double skin = 0.0;              // neighbour skin [m]; 0 = 0.1 × smallest diameter at init
  bool sort_on_rebuild = true;    // reorder particles by cell at each rebuild (locality)
  // Keep the contact normals and lever arms that contacts() reports, in every step. Long
  // runs switch this off and call record_next_step() before the steps they output.
  bool record_contacts = true;
  // Below this many particles every loop runs on the calling thread: such steps are short
  // against the barriers of the step's ~8 parallel regions. A choice, not yet a measured
  // optimum (docs/performance.md, "Threads"). Results do not depend on it.
  std::size_t min_parallel_particles = 2000;
};

// One touching contact, as written to output. Particle pairs have wall = -1.
struct ContactRecord {
  ParticleId id_i = -1, id_j = -1;  // id_j = -1 for a wall contact
  int wall = -1;                    // wall index, or -1
  Vec3 point = Vec3::Zero();        // contact point [m]
  Vec3 normal = Vec3::Zero();       // unit normal, i -> j (or i -> wall)
  double fn = 0.0;                  // normal force magnitude [N]
  Vec3 ft = Vec3::Zero();           // tangential force on i [N]
  Vec3 moment = Vec3::Zero();       // rolling moment on i [N·m]
  double overlap = 0.0;             // [m]
};

class Simulation {
 public:
  Particles particles;
  std::vector<Wall> walls;
  Domain domain;
  SimulationParams params;

  // Must be called once after particles, walls, domain and params are set, and may be
  // called again after a change of parameters. Chooses the skin if 0; checks the time
  // step is set.
  void init();

  // One leapfrog step: forces at x(t) with v(t − dt/2), then v(t + dt/2), x(t + dt).
  void step();
  // Keep contact records in the next step even if params.record_contacts is off.
  void record_next_step() { record_next_ = true; }
  void run(std::int64_t n) { for (std::int64_t k = 0; k < n; ++k) step(); }

  double time() const { return time_; }
  std::int64_t step_count() const { return steps_; }
  void set_clock(std::int64_t steps, double time) { steps_ = steps; time_ = time; }
  std::int64_t rebuild_count() const { return list_.rebuild_count(); }
  std::int64_t patch_count() const { return list_.patch_count(); }  // neighbour lists patched after crushes

  // Stable time step estimate: safety × min over free particles of the single-spring
  // critical step (translational and rotational) [s].
  double stable_time_step(double safety) const;

  // Particle set changes: call before adding or removing particles, so that contact
  // history is archived by id and a rebuild is forced.
  void begin_particle_change();
  // Crushing, instead of begin_particle_change(): the particle in slot k (centre
  // `parent_centre` [m]) has been replaced in place (Particles::replace) and `count`
  // particles appended from slot `first_new` on (Particles::add), all inside its sphere.
  // The next step patches the neighbour list instead of searching anew: the new particles
  // take over the old one's candidates (every partner of a fragment lies within the old
  // sphere's reach, and the fragments' growth uses up the skin like a displacement), with
  // fresh history; the rest of the list and its history stay as they are.
  void note_fragments(std::size_t k, const Vec3& parent_centre, std::size_t first_new, int count);

  // Touching contacts of the last step: pairs with id_i < id_j sorted by ids, then wall
  // contacts sorted by (id, wall). Throws std::logic_error if the last step kept no records.
  std::vector<ContactRecord> contacts() const;
  // Number of touching contacts of each particle in the last step (pairs and walls),
  // counted on demand (the step loop does not need it).
  std::vector<std::uint16_t> coordination() const;
  // Σ ½ m v² + ½ I ω² with physical masses and the half-step velocities v(t − dt/2) [J].
  double kinetic_energy() const;
  // Work done by local damping in the last step [J]: Σ dt·(F_d·v + M_d·ω) over free particles,
  // with the step's mid velocities (v(t − dt/2) + v(t + dt/2))/2 on the inertial masses, so
  // that ΔKE = work of contacts, gravity and damping holds exactly in the leapfrog. Negative
  // when damping removes energy; 0 without damping.
  double last_damping_work() const { return integrator_.damping_work(); }

  // Contact history of a particle pair, by ids, oriented as the force on `a`, if the pair
  // is in the neighbour list (for tests and state files).
  bool pair_history(ParticleId a, ParticleId b, ContactHistory& out) const;

  // All stored contact history (pairs and walls), keyed by ids; for saving a state.
  using HistoryEntry = crushbox::HistoryEntry;
  std::vector<HistoryEntry> history() const;
  // Replaces the history (restoring a state); takes effect at the next rebuild, which it forces.
  void set_history(std::vector<HistoryEntry> entries);

 private:
  void rebuild();
  void patch();
  void archive_history();
  void wrap_periodic();
  void gather();
  void mark_zone();
  bool needs_rebuild() const;

  NeighbourList list_;
  ContactArchive archive_;  // history by id while the list is stale (particle change, restore)
  PairForces pairs_;
  WallContacts wall_contacts_;
  Integrator integrator_;
  std::vector<std::uint8_t> zone_;  // by slot: 2 seed, 1 listed neighbour, 0 bulk; empty: no zone (mark_zone)

  bool parallel_ = true;  // params.min_parallel_particles reached at the last list update
  double time_ = 0.0;     // [s]
  std::int64_t steps_ = 0;
  bool initialised_ = false;
  bool force_rebuild_ = true;
  bool record_next_ = false, recorded_ = false;
};

}  // namespace crushbox
