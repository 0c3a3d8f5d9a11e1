// The numerical direct shear apparatus of docs/spec.md §2.4 (docs/shear.md): split box walls,
// flaps, servo-controlled platen, specimen generation, the stage logic (compress →
// consolidate → shear) and the measurements. No file I/O: io/shear_state.cpp saves and
// restores everything held here.
#pragma once
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "crushbox/core/simulation.hpp"
#include "crushbox/core/stress_history.hpp"
#include "crushbox/shear/config.hpp"

namespace crushbox::shear {

// Wall indices in Simulation::walls.
enum WallIndex : int {
  kBottom = 0,
  kLowerXm, kLowerXp,  // lower box x-walls, z ∈ [0, H/2], fixed
  kUpperXm, kUpperXp,  // upper box x-walls, z ∈ [H/2, top], move with the upper box
  kYm, kYp,            // front/back, full height, spanning the whole travel, fixed
  kPlaten,             // top platen (normal −z), servo in z, moves with the upper box in x
  kFlapUpper,          // z = H/2, on the upper box's trailing (−x) wall, extends in −x
  kFlapLower,          // z = H/2, on the lower box's leading (+x) wall, extends in +x
  kWallCount
};
const char* wall_name(int w);

// compress → consolidate → consolidated (end of `prepare`) → shear → done (end of `shear`).
enum class Stage : int { compress = 0, consolidate = 1, consolidated = 2, shear = 3, done = 4 };
const char* stage_name(Stage s);

// Steps of the children's growth ramp that last `duration` [s] at time step `dt` [s]:
// round(duration / dt), at least 1. The one place the duration becomes a step count.
std::int64_t growth_steps_for(double duration, double dt);

// Inertial number I = (v/h)·d·√(ρ/σ) of a specimen of height h [m] sheared at v [m/s],
// for particles of diameter d [m] and (inertial) density ρ [kg/m³] under the stress σ
// [Pa]: v/h is the nominal shear rate γ̇. The one place of the formula (the series, and
// the smallest particles in Balances).
double inertial_number(double shear_velocity, double height, double diameter, double density, double stress);

// One row of the measured series.
struct SeriesRow {  // one row of a series group: each member is named as its HDF5 column
  std::int64_t step = 0;
  double time = 0;                      // [s]
  std::int32_t stage = 0;
  double shear_displacement = 0;        // u [m]
  double shear_stress_nominal = 0;      // shear force / W² [Pa]
  double shear_stress_corrected = 0;    // shear force / (W·(W − u)) [Pa]
  // x-force the specimen puts on the lower box / W² [Pa]: equals the nominal shear stress in
  // quasi-static equilibrium; the difference is what it takes to drive the upper half (local
  // damping acts on absolute velocities, so moving particles feel a drag)
  double shear_stress_lower_box = 0;
  double axial_stress = 0;              // platen force / W² [Pa]
  double height = 0;                    // platen height above the bottom [m]
  double height_change = 0;             // height − height at the start of shear [m]
  double porosity = 0;                  // [-]
  std::int64_t particle_count = 0;
  double kinetic_energy = 0;            // [J]
  double unbalanced_force_ratio = 0;    // [-] (docs/shear.md)
  double coordination = 0;              // 2·(particle pairs in contact)/N [-]
  double inertial_number = 0;           // (v/h)·d̄·√(ρ/σ_target), shear stage only [-]
  std::int64_t platen_contacts = 0;
  std::int64_t outside = 0;             // particle centres outside the box (must stay 0)
  std::int64_t crush_events[4] = {0, 0, 0, 0};  // cumulative crush events by generation 0..3
  double wall_work = 0;                 // work done by the walls on the particles since shear start [J]
  double damping_work = 0;              // work done by local damping since shear start [J] (< 0: removed)
};

// A contact and particle snapshot (fabric, docs/spec.md §2.5).
struct Snapshot {
  double target = 0;           // requested shear displacement [m]
  std::int64_t step = 0;
  double displacement = 0;     // actual [m]
  std::vector<ContactRecord> contacts;  // canonical order (pairs id_i < id_j, then walls)
  std::vector<ParticleId> id;
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<std::int32_t> generation;
  std::vector<ParticleId> parent;  // −1 for original particles
};

// Summary of the consolidation, fixed at its end.
struct ConsolidationSummary {
  std::int64_t steps = 0;      // steps in compress + consolidate
  double time = 0;             // simulated [s]
  double porosity = 0, coordination = 0, ufr = 0, sigma_axial = 0, height = 0;
  std::int64_t particles = 0;
};

// Platen stress deviation statistics over the shear stage (every step).
struct ServoStats {
  double sum_dev = 0, sum_abs = 0, max_abs = 0;  // of (σ − σ_target)/σ_target
  std::int64_t count = 0;
  double mean_dev() const { return count ? sum_dev / count : 0.0; }
  double mean_abs() const { return count ? sum_abs / count : 0.0; }
};

// Generated size distribution vs the target sieve table (Fig. 4).
struct GradationReport {
  std::vector<double> size;            // sieve sizes [m]
  std::vector<double> target_passing;  // mass fraction [0..1]
  std::vector<double> generated_passing;
};

// The balances of a shear run, stored in the result's /crushing group (docs/shear.md; each
// member is named as its attribute there): mass, volume and work since the start of shear,
// the energy bookkeeping of crushing summed over the crush events, and the inertial number
// of the smallest particles.
struct Balances {
  std::int64_t events = 0;            // crush events so far
  std::int64_t growing_children = 0;  // children still growing
  double mass_initial = 0, mass_final = 0;      // Σ physical masses at shear start / now [kg]
  double volume_initial = 0, volume_final = 0;  // Σ particle volumes at shear start / now [m³]
  double missing_volume = 0;          // volume the growing children have yet to gain [m³]
  double wall_work = 0, damping_work = 0;  // since shear start [J]
  // Over the crush events [J]: Σ growth work, Σ and largest kinetic energy injected, and
  // Σ (children's kinetic energy at birth − the parent's).
  double growth_work_total = 0;
  double kinetic_energy_injected_total = 0, kinetic_energy_injected_max = 0;
  double kinetic_energy_change_at_birth_total = 0;
  double max_overlap_ratio = 0;       // the largest of the events
  double smallest_diameter = 0;       // of the particles now [m] (0 without particles)
  double smallest_inertial_number = 0;  // inertial_number at the smallest particle's inertial
                                        // (scaled) density ρ·s, the target stress and h now
};

class Apparatus {
 public:
  explicit Apparatus(const ShearConfig& cfg);

  ShearConfig cfg;
  Simulation sim;
  std::mt19937_64 rng;

  Stage stage = Stage::compress;
  std::int64_t stage_start_step = 0;
  // N_c of the servo gain: the platen's contacts in the last step, or the last nonzero count
  // while it touches nothing, so that the gain does not jump at re-contact (docs/shear.md, "Servo").
  std::int64_t platen_contacts = 1;
  double servo_integral_velocity = 0; // integral part of the platen velocity [m/s]
  double shear_start_height = 0;      // [m]
  double compression_end_height = 0;  // platen height when compression ended [m] (H, or above if jammed)
  std::int64_t shear_start_step = 0;
  ServoStats servo;
  ConsolidationSummary consolidation;
  GradationReport gradation;
  std::vector<SeriesRow> prepare_series, shear_series;
  std::vector<Snapshot> snapshots;
  std::int64_t crush[4] = {0, 0, 0, 0};
  // Crushing (shear stage, unless cfg.unbreakable): events, growing children, strengths.
  Fragmentation fragmentation;
  // Every original's largest octahedral shear stress in shear, breakable or not.
  StressHistory stress_history;
  double wall_work = 0;               // work of the walls on the particles in shear [J]
  double damping_work = 0;            // work of local damping on the particles in shear [J]
  double shear_start_mass = 0;        // Σ physical masses at the start of shear [kg]
  double shear_start_volume = 0;      // Σ particle volumes at the start of shear [m³]
  double prepared_stiffness_scale = 0; // contact.stiffness_scale the specimen was prepared at (0: the run's) [-]
  double total_mass() const;          // Σ physical masses now [kg]

  // Geometry and derived numbers.
  double loose_height() const { return loose_height_; }
  double top() const { return top_; }          // top of the walls [m]
  double solid_volume() const;                 // Σ V_p [m³]
  double mean_diameter() const;                // number mean [m]
  double displacement() const;                 // u [m]
  double height() const { return sim.walls[kPlaten].centre.z(); }
  double area() const { return cfg.box_width * cfg.box_width; }

  // Creates the walls (at u = 0, platen at the loose height), the particles, dt and skin;
  // throws std::runtime_error if the particles cannot be placed.
  void generate_specimen();
  // Walls and simulation parameters only (restoring a state fills in the rest).
  void build_walls(double loose_height);
  void set_params(double dt, double skin);
  // The contact law of the run: the config's, stiffnesses times contact.stiffness_scale.
  ContactParams contact_params() const;
  // A consolidated state prepared at stiffness scale `prepared` sheared at the run's softer
  // cfg.stiffness_scale (docs/shear.md, "Softening a prepared specimen"): every elastic spring
  // keeps its deformation, so the stored shear forces and rolling moments scale by
  // cfg.stiffness_scale / prepared with kn and ks, and dt grows by the inverse square root,
  // the step a preparation at the run's scale takes. Throws std::invalid_argument if the run
  // is stiffer than the state (that would multiply every contact force at once).
  void soften_prepared_contacts(double prepared);
  // Contact friction of the current stage (compression has its own, see ShearConfig).
  void apply_stage_params();

  // The shear schedule, in shear steps j = 1, 2, … (the step taken after j − 1 of them): the
  // velocity ramps up over the first ramp steps (docs/shear.md, "Stages"), and every
  // displacement-keyed output is taken at the step whose nominal displacement is nearest.
  std::int64_t shear_ramp_steps() const;
  double shear_velocity_at(std::int64_t j) const;      // upper box velocity in step j [m/s]
  double shear_displacement_after(std::int64_t j) const;  // nominal u after j steps [m]
  std::int64_t shear_step_at(double u) const;           // the step whose u is nearest u [m]
  std::int64_t shear_steps_total() const;
  std::vector<std::int64_t> shear_series_steps() const;  // rows between the first and the last step
  std::vector<std::int64_t> snapshot_steps() const;

  // Sets wall velocities for the coming step (stage logic, servo), then steps.
  // `record` keeps contact records for a measurement after the step.
  void advance(bool record);
  // Measurement after a recorded step.
  SeriesRow measure(bool need_contacts_records = true);
  // Balances of the run now (the end of shear, for the result file).
  Balances balances() const;
  // Unbalanced-force ratio from the last (recorded) step.
  double unbalanced_force_ratio() const;
  // Particle centres outside the container (lower ∪ upper box) now.
  std::int64_t count_outside() const;
  // Snapshot of the last recorded step (the final state has no contacts: target < 0).
  Snapshot snapshot(double target) const;
  Snapshot particle_snapshot() const;
  // Number of particle-particle contacts and platen contacts in the last recorded step.
  void count_contacts(std::int64_t& pairs, std::int64_t& platen) const;

  // Stage transitions (called by the run loop after measurements).
  void begin_consolidation();
  void finish_consolidation(const SeriesRow& last);
  void begin_shear();

  // Blow-up check: non-finite values, a particle faster than instability_speed, a
  // particle outside every wall. Empty if fine, else the reason.
  std::string instability() const;

 private:
  double loose_height_ = 0, top_ = 0;
  std::vector<double> draw_diameters();
};

}  // namespace crushbox::shear
