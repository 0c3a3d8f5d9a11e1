// The direct shear apparatus' run configuration (docs/shear.md lists every key), as plain
// values in SI units. Parsed and converted once, from the YAML run config, by
// io/shear_config.cpp; nothing here reads files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "crushbox/core/fragmentation.hpp"
#include "crushbox/physics/contact_law.hpp"

namespace crushbox::shear {

// One row of a sieve table: size [m] and the mass fraction passing it [0..1].
struct SieveRow {
  double size = 0.0;
  double passing = 0.0;
};

struct ShearConfig {
  std::string description;
  std::uint64_t seed = 1;
  double axial_stress = 150e3;  // σ_target on the platen [Pa]

  // box (SPEC §2.4)
  double box_width = 0.088;   // W, square plan W × W [m]
  double box_height = 0.056;  // H, split at H/2 [m]

  // specimen
  double porosity = 0.455;              // target n, sets the particle count
  double diameter = 0.005;              // monodisperse diameter [m] (no gradation)
  std::vector<SieveRow> gradation;      // ascending size; empty = monodisperse
  double gaussian_sigma_fraction = 0.25; // σ of the Gaussian inside a sieve interval / interval width
  double density = 2650.0;              // [kg/m³]
  double loose_porosity = 0.7;          // porosity of the taller placement space
  std::int64_t placement_attempts = 200000;  // random tries per particle before giving up

  // contact and dynamics (SPEC §2.1)
  ContactParams contact;              // kn, ks as given, mu, mu_roll (dashpots off)
  double stiffness_scale = 1.0;       // multiplies kn and ks in the run (Apparatus::contact_params) [-]
  double wall_friction = 0.0;
  double wall_rolling_friction = 0.0;
  double local_damping = 0.7;         // PFC local damping α while preparing [-]
  // Shear stage (keys shear.local_damping, shear.contact_damping_ratio; docs/shear.md,
  // "Damping while shearing"): local damping acts on absolute velocities and drags the
  // translating upper half; a contact dashpot acts on relative velocities only.
  double shear_local_damping = 0.7;   // α during shear [-]
  std::string shear_damping_frame = "box_halves";  // or "absolute" (DampingFrame)
  double shear_contact_damping = 0.0; // contact dashpot during shear, fraction of critical [-]
  double gravity = 9.81;              // [m/s²], along −z
  double dt_safety = 0.3;

  // compression by the platen (a velocity ramp down to the box height)
  double compress_velocity = 0.5;     // [m/s]
  double compress_ramp = 0.005;       // slow down over this last distance [m]
  double compress_min_fraction = 0.05; // of compress_velocity, at the end of the ramp
  // Particle sliding friction while compressing [-]: calibrated so that the packing jams near
  // the target porosity everywhere at once; 0 leaves a dense plug under the platen above a
  // loose bottom (docs/shear.md, compression).
  double compress_friction = 0.25;
  double compress_rolling_friction = 0.0;  // particle rolling friction while compressing
  // In the ramp, compression also ends once the platen stress exceeds this × the axial stress:
  // the packing has jammed above H, and pushing a jammed frictional packing on to H would
  // squeeze it to hundreds of MPa and blow it up (a 36 × 36 × 24 mm box at friction 0.25).
  // 100: the fast platen's dynamic push reaches 30× at the top of the ramp (2000 mm/s,
  // frictionless), jammed packings 290× and more.
  double compress_jam_stress_factor = 100.0;

  // consolidation under the servo
  double ufr_target = 1e-5;
  double stress_tolerance = 0.005;    // |σ − σ_target| / σ_target at the end
  std::int64_t consolidation_max_steps = 5000000;
  std::int64_t check_every = 200;     // steps between UFR checks (and prepare series rows)

  // servo (platen)
  double servo_alpha = 0.5;
  double servo_max_velocity = 0.1;    // [m/s]
  double servo_integral = 1e-3;       // integral gain β per step (0 = proportional only)

  // shear
  double shear_velocity = 0.05;       // [m/s]
  double shear_displacement = 0.0176; // [m]
  double shear_ramp = 0.0;            // displacement imposed while the velocity ramps up from 0 [m]
  double flap_length = 0.0;           // [m]; resolved at load (never 0 after it)

  // crushing (SPEC §2.2–2.3), in the shear stage only
  bool unbreakable = true;
  CrushParams crushing;               // its seed defaults to `seed` (resolved at load)
  // Duration of the children's radius growth [s] (crushing.growth_ms): simulated time, so
  // the siblings' overlap is released at the same pace whatever dt, stiffness or shear rate.
  // begin_shear() derives crushing.growth_steps from it at the shear stage's final dt.
  double growth_time = 7.5e-3;

  // output
  double series_every = 5e-5;         // shear displacement between series rows [m]
  std::vector<double> snapshots = {0.0, 0.0088, 0.0176};  // shear displacements [m]

  // long runs
  double checkpoint_interval = 600.0; // wall clock [s]
  std::int64_t rebuild_every = 20000; // forced neighbour rebuild (checkpoint opportunities)
  double instability_speed = 10.0;    // largest particle speed taken as a blow-up [m/s]
  double progress_percent = 5.0;      // log line interval without a terminal [%]

  double max_diameter() const { return gradation.empty() ? diameter : gradation.back().size; }
  double min_diameter() const { return gradation.empty() ? diameter : gradation.front().size; }
};

}  // namespace crushbox::shear
