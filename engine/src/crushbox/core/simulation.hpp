// The time-step loop: contact detection (cell grid + Verlet skin), one force pass over
// particle pairs and particle–wall candidates, a gather pass that sums forces, torques
// and the average stress per particle in a fixed order, and the leapfrog integrator
// with PFC local damping.
//
// Determinism: every pair's force is computed independently and written to its own slot;
// each particle then sums its slots in list order. No floating-point atomics, no
// thread-dependent reductions: the same input gives the same bytes on any thread count.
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

  // Stable time step estimate: safety × min over free particles of the single-spring
  // critical step (translational and rotational) [s].
  double stable_time_step(double safety) const;

  // Particle set changes (fragmentation): call before adding or removing particles,
  // so that contact history is archived by id and a rebuild is forced.
  void begin_particle_change();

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
  void archive_history();
  void index_archive();
  const HistoryEntry* find_archived(ParticleId a, ParticleId b) const;
  void wrap_periodic();
  void sort_by_cell();
  void build_pairs();
  void build_wall_candidates();
  void compute_pair_forces(bool record);
  ContactHistory pair_history_at(std::size_t p) const;
  void add_pair_stress(Sym3& s, std::size_t p, double arm) const;
  void compute_wall_forces_and_gather();
  void integrate();
  bool needs_rebuild() const;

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

  // Half neighbour list, CSR by first particle index i (pair_off_), second index j > i.
  // Flat structure of arrays, so that the pair loop runs over all pairs and vectorises.
  std::vector<std::uint32_t> pair_off_, pair_i_, pair_j_;
  // periodic image of j, −1/0/+1 box lengths per axis, two bits per axis (32-bit: the
  // lane width of the pair indices in the vector loop)
  std::vector<std::int32_t> pair_shift_;
  // the neighbour search's per-thread candidate buffers and their blocks of i (build_pairs)
  struct Candidate { std::uint32_t j; std::int32_t shift; };
  std::vector<std::vector<Candidate>> build_buf_;
  std::vector<std::size_t> build_block_;
  // contact history: shear spring force and rolling moment on i [N], [N·m]
  std::vector<double> hfx_, hfy_, hfz_, hmx_, hmy_, hmz_;
  // per-pair constants cached at rebuild: dashpot coefficients [N·s/m] (masses do not
  // change between rebuilds; radii may, so R̄ is computed in the kernel)
  std::vector<double> pair_damp_n_, pair_damp_s_;
  // Per-step results by pair p, exact zeros for pairs not touching: force on i [N] (j gets
  // −F), torque on i and on j (lever arm × force + rolling moment) [N·m], sym(n ⊗ F) [N]
  // (times a_i, a_j it is the stress·volume of i, j: (x_c − x_i) ⊗ F = a_i·n ⊗ F and
  // (x_c − x_j) ⊗ (−F) = a_j·n ⊗ F), half the overlap δ/2 [m] (a_i = R_i − δ/2, a_j =
  // R_j − δ/2, recomputed by the gather with the same expression); and, on recorded steps
  // only, for contacts(): unit normal n, contact point at force time [m], rolling moment [N·m].
  std::vector<double> pfx_, pfy_, pfz_, ptx_, pty_, ptz_, pqx_, pqy_, pqz_;
  std::vector<double> psxx_, psyy_, pszz_, psyz_, psxz_, psxy_, phalf_;
  std::vector<double> pnx_, pny_, pnz_, pcx_, pcy_, pcz_, pmx_, pmy_, pmz_;
  std::vector<std::uint32_t> pair_touch_;
  // reverse list: for each particle, the pairs where it is the second member
  std::vector<std::uint32_t> rev_off_, rev_pair_;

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

  // history archived by id before a rebuild (sorted by key)
  std::vector<HistoryEntry> archive_;
  std::vector<std::uint32_t> archive_first_;  // CSR of archive_ by a (index_archive)
  bool archived_ = false;

  bool record_next_ = false, recorded_ = false;
};

}  // namespace crushbox
