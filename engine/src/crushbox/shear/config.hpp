// The direct shear apparatus' run configuration, as plain values in SI units. The run-config
// key of each member, its default, range and doc are one row of the key table in
// io/shear_config.cpp (listed by `crushbox keys`, docs/shear.md); the parser fills every
// member from it, so the members carry no defaults of their own. Nothing here reads files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "crushbox/core/fragment_replacement.hpp"
#include "crushbox/physics/contact_law.hpp"

namespace crushbox::shear {

// One row of a sieve table: size [m] and the mass fraction passing it [0..1].
struct SieveRow {
  double size = 0.0;
  double passing = 0.0;
};

// How local damping measures velocities while shearing (shear.damping_frame).
enum class ShearDampingFrame {
  box_halves,  // relative to the box half that holds the particle's centre
  absolute,    // PFC's form: absolute velocities
  layers,      // relative to the mean velocity and spin of the particle's horizontal layer
};

struct ShearConfig {
  std::string description;
  std::uint64_t seed = 0;
  double axial_stress = 0;  // σ_target on the platen [Pa]

  // box (docs/spec.md §2.4)
  double box_width = 0;   // W, square plan W × W [m]
  double box_height = 0;  // H, split at H/2 [m]

  // specimen
  double porosity = 0;                 // target n, sets the particle count [-]
  double diameter = 0;                 // monodisperse diameter [m] (no gradation)
  std::vector<SieveRow> gradation;     // ascending size; empty = monodisperse
  double gaussian_sigma_fraction = 0;  // σ of the Gaussian inside a sieve interval / interval width [-]
  double density = 0;                  // [kg/m³]
  double loose_porosity = 0;           // porosity of the taller placement space [-]
  std::int64_t placement_attempts = 0; // random tries per particle before giving up

  // contact and dynamics (docs/spec.md §2.1)
  ContactParams contact;               // kn, ks as given [N/m], mu, mu_roll (dashpots off)
  double stiffness_scale = 0;          // multiplies kn and ks in the run (Apparatus::contact_params) [-]
  double wall_friction = 0;            // [-]
  double wall_rolling_friction = 0;    // [-]
  double local_damping = 0;            // PFC local damping α while preparing [-]
  // Shear stage (docs/shear.md, "Damping while shearing"): local damping acts on absolute
  // velocities and drags the translating upper half; a contact dashpot acts on relative
  // velocities only.
  double shear_local_damping = 0;      // α during shear [-]
  double shear_crush_damping = 0;      // α on growing children and their listed neighbours [-]
  ShearDampingFrame shear_damping_frame = ShearDampingFrame::box_halves;
  double shear_damping_layer = 0;      // layer thickness of the `layers` frame [m]
  double shear_contact_damping = 0;    // contact dashpot during shear, fraction of critical [-]
  double gravity = 0;                  // [m/s²], along −z
  double dt_safety = 0;                // [-]

  // compression by the platen (a velocity ramp down to the box height)
  double compress_velocity = 0;        // [m/s]
  double compress_ramp = 0;            // slow down over this last distance [m]
  double compress_min_fraction = 0;    // of compress_velocity, at the end of the ramp [-]
  double compress_friction = 0;        // particle sliding friction while compressing [-]
  double compress_rolling_friction = 0;  // particle rolling friction while compressing [-]
  // In the ramp, compression also ends once the platen stress exceeds this × the axial
  // stress: the packing has jammed above H (docs/shear.md, compression) [-].
  double compress_jam_stress_factor = 0;

  // consolidation under the servo
  double ufr_target = 0;               // [-]
  double stress_tolerance = 0;         // |σ − σ_target| / σ_target at the end [-]
  std::int64_t consolidation_max_steps = 0;
  std::int64_t check_every = 0;        // steps between UFR checks (and prepare series rows)

  // servo (platen)
  double servo_alpha = 0;              // [-]
  double servo_max_velocity = 0;       // [m/s]
  double servo_integral = 0;           // integral gain β per step (0 = proportional only) [-]

  // shear
  double shear_velocity = 0;           // [m/s]
  double shear_displacement = 0;       // [m]
  double shear_ramp = 0;               // displacement imposed while the velocity ramps up from 0 [m]
  double flap_length = 0;              // [m]

  // crushing (docs/spec.md §2.2–2.3), in the shear stage only
  bool unbreakable = false;
  CrushParams crushing;                // growth_stress_limit and growth_steps are derived
  // Duration of the children's radius growth [s] (crushing.growth_ms): simulated time, so
  // the siblings' overlap is released at the same pace whatever dt, stiffness or shear rate.
  // begin_shear() derives crushing.growth_steps from it at the shear stage's final dt.
  double growth_time = 0;
  double growth_pause_stress_ratio = 0;  // crushing.growth_stress_limit / axial_stress [-]

  // output
  double series_every = 0;             // shear displacement between series rows [m]
  std::vector<double> snapshots;       // shear displacements [m]

  // long runs
  double checkpoint_interval = 0;      // wall clock [s]
  std::int64_t rebuild_every = 0;      // forced neighbour rebuild (checkpoint opportunities)
  double instability_speed = 0;        // largest particle speed taken as a blow-up [m/s]
  double progress_percent = 0;         // log line interval without a terminal [%]

  double max_diameter() const { return gradation.empty() ? diameter : gradation.back().size; }
  double min_diameter() const { return gradation.empty() ? diameter : gradation.front().size; }
};

}  // namespace crushbox::shear
