// The time-step loop: contact detection (cell grid + Verlet skin, patched after crushes),
// one force pass over particle pairs that adds into both particles, a per-particle pass
// over the few cross pairs and the wall candidates, and the leapfrog integrator with PFC
// local damping.
//
// Determinism: the pairs are cut into slabs of the storage that touch only the next slab;
// even slabs run in parallel, then odd ones, so every particle receives its sums in list
// order. No floating-point atomics, no thread-dependent reductions: the same input gives
// the same bytes on any thread count (docs/ARCHITECTURE.md, "Determinism").
#pragma once
#include <cstdint>
#include <vector>

#include "crushbox/core/domain.hpp"
#include "crushbox/core/particles.hpp"
#include "crushbox/core/wall.hpp"
#include "crushbox/physics/contact_law.hpp"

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

struct SimulationParams {
  ContactParams contact;          // particle–particle (walls use kn, ks, dashpots from here,
                                  // friction and rolling friction from the wall)
  Vec3 gravity = Vec3::Zero();    // [m/s²]
  double local_damping = 0.0;     // PFC local damping α [-], applied to forces and moments
  DampingFrame damping_frame;     // velocities local damping is measured against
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
  std::int64_t rebuild_count() const { return rebuilds_; }
  std::int64_t patch_count() const { return patches_; }  // neighbour lists patched after crushes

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
  double last_damping_work() const { return damping_work_; }

  // Contact history of a particle pair, by ids, oriented as the force on `a`, if the pair
  // is in the neighbour list (for tests and state files).
  bool pair_history(ParticleId a, ParticleId b, ContactHistory& out) const;

  // All stored contact history (pairs and walls), keyed by ids; for saving a state.
  struct HistoryEntry {
    ParticleId a, b;  // b = -1 - wall index for wall contacts
    ContactHistory h; // oriented as acting on a
  };
  std::vector<HistoryEntry> history() const;
  // Replaces the history (restoring a state); takes effect at the next rebuild, which it forces.
  void set_history(std::vector<HistoryEntry> entries);

 private:
  void rebuild();
  void patch_fragments();
  void index_cross();
  void archive_history();
  void index_archive();
  const HistoryEntry* find_archived(ParticleId a, ParticleId b) const;
  void wrap_periodic();
  void sort_by_cell();
  void build_pairs();
  void build_wall_candidates();
  struct PairList;
  template <class Use>
  void for_pair_chunks(PairList& L, std::size_t begin, std::size_t end, bool record, Use&& use);
  void compute_pair_forces(bool record);
  void compute_wall_forces_and_gather();
  void integrate();
  bool needs_rebuild() const;

  bool parallel_ = true;  // params.min_parallel_particles reached at the last list update

  double time_ = 0.0;
  std::int64_t steps_ = 0, rebuilds_ = 0;
  double damping_work_ = 0.0;        // [J], last step
  std::vector<double> damping_w_;    // per particle, summed in index order (determinism)
  bool initialised_ = false;
  bool force_rebuild_ = true;

  // cell grid
  struct Grid {
    std::array<int, 3> n{1, 1, 1};
    Vec3 origin = Vec3::Zero(), size = Vec3::Ones();
    std::vector<std::uint32_t> cell_start, cell_particles;  // CSR of particle indices per cell
  } grid_;

  // Candidate pairs (i, j > i by index) as flat structure of arrays, so that the pair
  // law runs over them in one loop GCC vectorises.
  struct PairList {
    std::vector<std::uint32_t> i, j;
    // periodic image of j, −1/0/+1 box lengths per axis, two bits per axis (32-bit: the
    // lane width of the pair indices in the vector loop)
    std::vector<std::int32_t> shift;
    // dashpot coefficients cached at the build [N·s/m] (masses do not change between
    // builds; radii may, so R̄ is computed in the kernel)
    std::vector<double> damp_n, damp_s;
    // contact history, acting on i: shear spring force [N], rolling moment [N·m]
    std::vector<double> hfx, hfy, hfz, hmx, hmy, hmz;
    std::vector<std::uint32_t> touch;  // touching in the last force pass (32-bit: the kernel's lane width)
    // recorded steps only, for contacts(): force on i [N], unit normal, contact point at
    // force time [m], rolling moment on i [N·m], half the overlap δ/2 [m]
    std::vector<double> fx, fy, fz, nx, ny, nz, cx, cy, cz, mx, my, mz, half;

    std::size_t size() const { return j.size(); }
    void resize(std::size_t np);  // history and touch zeroed; records dropped
    // appends a pair with no history; records dropped
    void append(std::uint32_t a, std::uint32_t b, std::int32_t code, double dn, double ds);
    void ensure_records();
    ContactHistory history_at(std::size_t p) const;
    void set_history_at(std::size_t p, const ContactHistory& h, double sign);
  };
  // The search's candidates, CSR by i (pair_off_), are split at every build into:
  // - direct_: pairs whose j lies in i's slab or in the next one. Slabs are contiguous
  //   ranges of the cell-sorted storage (slab_), so a slab's pairs write to two slabs
  //   only: even slabs run in parallel, then odd ones, each pair adding its force, torques
  //   and stress straight into both particles. No per-pair result slots, and every
  //   particle receives its sums in an order fixed by the list, not by the threads.
  // - cross_: the rest (periodic wrap-around between the first and last slab, or slabs
  //   thinner than a pair's reach): results stored per pair, summed per particle after.
  std::vector<std::uint32_t> pair_off_;  // CSR of direct_ by i
  PairList direct_, cross_;
  std::vector<std::uint32_t> slab_;      // slab boundaries, particle indices (S + 1)
  // cross_ results by pair: force on i [N], torques on i and j [N·m], sym(n ⊗ F) [N], lever
  // arms a_i, a_j [m]; and, per particle, its cross pairs (2·pair + 0 as i, + 1 as j)
  std::vector<double> xfx_, xfy_, xfz_, xtix_, xtiy_, xtiz_, xtjx_, xtjy_, xtjz_;
  std::vector<double> xsxx_, xsyy_, xszz_, xsyz_, xsxz_, xsxy_, xai_, xaj_;
  std::vector<std::uint32_t> xoff_, xref_;
  // the neighbour search's per-thread candidate buffers and their blocks of i (build_pairs)
  struct Candidate { std::uint32_t j; std::int32_t shift; };
  std::vector<std::vector<Candidate>> build_buf_;
  std::vector<std::size_t> build_block_;

  // particle–wall candidates, CSR by particle index
  std::vector<std::uint32_t> wc_off_;
  std::vector<std::uint16_t> wc_wall_;
  std::vector<ContactHistory> wc_hist_;
  std::vector<Vec3> wc_f_, wc_m_, wc_n_, wc_point_;
  std::vector<double> wc_a_;
  std::vector<std::uint8_t> wc_touch_;
  std::vector<ContactParams> wall_params_;

  // state at the last rebuild, for the skin criterion
  std::vector<Vec3> x_build_;
  std::vector<double> r_build_;
  std::vector<Vec3> wall_build_;
  Vec3 box_build_ = Vec3::Zero();

  // crushes since the list was last updated (note_fragments), and their old slots, whose
  // pairs' history died with the crushed particle
  struct Fragments { std::uint32_t slot, first_new, count; Vec3 parent_centre; };
  std::vector<Fragments> fragments_;
  std::vector<std::uint8_t> renewed_;
  std::int64_t patches_ = 0;

  // history archived by id before a rebuild (sorted by key)
  std::vector<HistoryEntry> archive_;
  std::vector<std::uint32_t> archive_first_;  // CSR of archive_ by a (index_archive)
  bool archived_ = false;

  bool record_next_ = false, recorded_ = false;
};

}  // namespace crushbox
