#include "crushbox/io/shear_config.hpp"
#include "crushbox/io/yaml_checked.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace crushbox {

namespace {

using json = nlohmann::ordered_json;

// ------------------------------------------------------------------ YAML access with checks
// (the same rules as io/scene.cpp: unknown and duplicate keys, wrong types, ranges, all
// reported as "file:line: key.path: what")

using namespace yaml_checked;

// A key that is no longer read, and what to write instead.
struct Retired {
  std::string key, hint;
};

class MapView {
 public:
  MapView(const Ctx& c, const Value& v, std::vector<std::string> allowed, const std::vector<Retired>& retired = {})
      : c_(c), self_(v), allowed_(std::move(allowed)) {
    if (v.node.IsNull()) return;  // an empty section: all defaults
    if (!v.node.IsMap()) c.fail(v.mark, v.path, "expected a mapping (key: value lines), got " + describe(v.node));
    for (auto it = v.node.begin(); it != v.node.end(); ++it) {
      const YAML::Node key = it->first, val = it->second;
      if (!key.IsScalar()) c.fail(key.Mark(), v.path, "keys must be plain names");
      const std::string name = key.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), name) == allowed_.end()) {
        for (const Retired& r : retired)
          if (r.key == name) c.fail(key.Mark(), join(v.path, name), "no longer a key: " + r.hint);
        std::string list;
        for (const auto& a : allowed_) list += (list.empty() ? "" : ", ") + a;
        c.fail(key.Mark(), join(v.path, name), "unknown key (allowed here: " + list + ")");
      }
      if (find(name)) c.fail(key.Mark(), join(v.path, name), "duplicate key");
      const bool use_key = val.IsNull() || val.Mark().is_null();
      entries_.push_back({val, use_key ? key.Mark() : val.Mark(), join(v.path, name)});
      names_.push_back(name);
    }
  }
  const Value* find(const std::string& key) const {
    for (std::size_t k = 0; k < names_.size(); ++k)
      if (names_[k] == key) return &entries_[k];
    return nullptr;
  }
  const Value& self() const { return self_; }
  std::string path(const std::string& key) const { return join(self_.path, key); }
  double number(const std::string& key, double def) const {
    const Value* v = find(key);
    return v && !v->node.IsNull() ? as_number(c_, *v) : def;
  }
  std::string text(const std::string& key, const std::string& def) const {
    const Value* v = find(key);
    return v && !v->node.IsNull() ? as_string(c_, *v) : def;
  }
  std::int64_t integer(const std::string& key, std::int64_t def) const {
    const Value* v = find(key);
    return v && !v->node.IsNull() ? as_integer(c_, *v) : def;
  }
  // The mark for an error about `key` (its value, or the section if it is defaulted).
  YAML::Mark mark(const std::string& key) const {
    const Value* v = find(key);
    return v ? v->mark : self_.mark;
  }

 private:
  const Ctx& c_;
  Value self_;
  std::vector<std::string> allowed_, names_;
  std::vector<Value> entries_;
};

void check(const Ctx& c, const MapView& m, const std::string& key, bool ok, const std::string& what) {
  if (!ok) c.fail(m.mark(key), m.path(key), what);
}

// A section that may be absent (all defaults).
Value section(const MapView& top, const std::string& key) {
  if (const Value* v = top.find(key)) return *v;
  return {YAML::Node(YAML::NodeType::Null), top.self().mark, key};
}

shear::ShearConfig build(const YAML::Node& root, const Ctx& c, json& out) {
  shear::ShearConfig cfg;
  if (root.IsNull()) c.fail(YAML::Mark(), "", "the run config is empty");
  const Value top_v{root, root.Mark(), ""};
  const MapView top(c, top_v,
                    {"description", "seed", "axial_stress_kPa", "box", "specimen", "contact", "dynamics", "compression",
                     "consolidation", "servo", "shear", "crushing", "output", "run"});
  if (const Value* v = top.find("description")) cfg.description = as_string(c, *v);
  {
    const std::int64_t s = top.integer("seed", 1);
    check(c, top, "seed", s >= 0, "must be >= 0");
    cfg.seed = static_cast<std::uint64_t>(s);
  }
  const double sigma_kpa = top.number("axial_stress_kPa", 150.0);
  check(c, top, "axial_stress_kPa", sigma_kpa > 0.0, "must be > 0 [kPa]");
  cfg.axial_stress = sigma_kpa * 1e3;

  // box
  const MapView box(c, section(top, "box"), {"width_mm", "height_mm"});
  cfg.box_width = box.number("width_mm", 88.0) * 1e-3;
  check(c, box, "width_mm", cfg.box_width > 0.0, "must be > 0 [mm]");
  cfg.box_height = box.number("height_mm", 56.0) * 1e-3;
  check(c, box, "height_mm", cfg.box_height > 0.0, "must be > 0 [mm]");

  // specimen
  const MapView sp(c, section(top, "specimen"),
                   {"porosity", "diameter_mm", "gradation", "gaussian_sigma_fraction", "density_kg_m3",
                    "loose_porosity", "placement_attempts"});
  cfg.porosity = sp.number("porosity", 0.455);
  check(c, sp, "porosity", cfg.porosity > 0.0 && cfg.porosity < 1.0, "must be in (0, 1)");
  const Value* grad = sp.find("gradation");
  const bool graded = grad && !grad->node.IsNull();
  if (graded && sp.find("diameter_mm"))
    c.fail(sp.mark("diameter_mm"), sp.path("diameter_mm"), "give either diameter_mm or gradation, not both");
  cfg.diameter = sp.number("diameter_mm", 5.0) * 1e-3;
  check(c, sp, "diameter_mm", cfg.diameter > 0.0, "must be > 0 [mm]");
  json grad_out = nullptr;
  if (graded) {
    if (!grad->node.IsSequence() || grad->node.size() < 2)
      c.fail(grad->mark, grad->path, "expected a sieve table: a list of at least 2 {size_mm, percent_passing}");
    grad_out = json::array();
    for (std::size_t k = 0; k < grad->node.size(); ++k) {
      const Value e = element(*grad, k);
      const MapView row(c, e, {"size_mm", "percent_passing"});
      if (!row.find("size_mm")) c.fail(e.mark, row.path("size_mm"), "required key is missing");
      if (!row.find("percent_passing")) c.fail(e.mark, row.path("percent_passing"), "required key is missing");
      shear::SieveRow r;
      r.size = row.number("size_mm", 0.0) * 1e-3;
      check(c, row, "size_mm", r.size > 0.0, "must be > 0 [mm]");
      const double pp = row.number("percent_passing", 0.0);
      check(c, row, "percent_passing", pp >= 0.0 && pp <= 100.0, "must be in [0, 100] [%]");
      r.passing = pp / 100.0;
      cfg.gradation.push_back(r);
      grad_out.push_back({{"size_mm", r.size * 1e3}, {"percent_passing", pp}});
    }
    // Ascending order (a table may be written largest first, as sieve tables often are).
    std::vector<std::size_t> idx(cfg.gradation.size());
    for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
    std::stable_sort(idx.begin(), idx.end(),
                     [&](std::size_t a, std::size_t b) { return cfg.gradation[a].size < cfg.gradation[b].size; });
    std::vector<shear::SieveRow> sorted;
    json sorted_out = json::array();
    for (std::size_t k : idx) { sorted.push_back(cfg.gradation[k]); sorted_out.push_back(grad_out[k]); }
    for (std::size_t k = 1; k < sorted.size(); ++k) {
      const Value e = element(*grad, idx[k]);
      if (!(sorted[k].size > sorted[k - 1].size)) c.fail(e.mark, e.path + ".size_mm", "sizes must be distinct");
      if (sorted[k].passing < sorted[k - 1].passing)
        c.fail(e.mark, e.path + ".percent_passing", "percent passing must not fall as the size grows");
    }
    if (sorted.front().passing != 0.0)
      c.fail(element(*grad, idx.front()).mark, element(*grad, idx.front()).path + ".percent_passing",
             "the smallest sieve must pass 0 % (it is the smallest particle size)");
    if (sorted.back().passing != 1.0)
      c.fail(element(*grad, idx.back()).mark, element(*grad, idx.back()).path + ".percent_passing",
             "the largest sieve must pass 100 % (it is the largest particle size)");
    cfg.gradation = sorted;
    grad_out = sorted_out;
  }
  cfg.gaussian_sigma_fraction = sp.number("gaussian_sigma_fraction", 0.25);
  check(c, sp, "gaussian_sigma_fraction", cfg.gaussian_sigma_fraction > 0.0, "must be > 0");
  cfg.density = sp.number("density_kg_m3", 2650.0);
  check(c, sp, "density_kg_m3", cfg.density > 0.0, "must be > 0 [kg/m^3]");
  cfg.loose_porosity = sp.number("loose_porosity", 0.7);
  check(c, sp, "loose_porosity", cfg.loose_porosity > cfg.porosity && cfg.loose_porosity < 1.0,
        "must be in (porosity, 1): the specimen is placed loosely, then compressed");
  check(c, sp, "loose_porosity", cfg.loose_porosity >= 0.62,
        "must be >= 0.62: random placement without overlap jams near a solid fraction of 0.38");
  cfg.placement_attempts = sp.integer("placement_attempts", 200000);
  check(c, sp, "placement_attempts", cfg.placement_attempts >= 1, "must be >= 1");
  // Reachable porosity: a random packing of equal spheres is not denser than about 0.36
  // (random close packing); a graded one can be denser.
  const double n_min = graded ? 0.2 : 0.36;
  check(c, sp, "porosity", cfg.porosity >= n_min,
        "cannot be reached: a random packing of " + std::string(graded ? "graded" : "equal") +
            " spheres is not denser than porosity " + (graded ? std::string("0.2") : std::string("0.36")));
  // Particle size against the box: at least 2 particles across each half of the box.
  const double dmax = cfg.max_diameter();
  const std::string size_key = graded ? "gradation" : "diameter_mm";
  check(c, sp, size_key, dmax <= cfg.box_height / 4.0 && dmax <= cfg.box_width / 4.0,
        "particle of " + std::to_string(dmax * 1e3) + " mm is larger than the box allows (at most a quarter of " +
            "box.height_mm and of box.width_mm)");
  {
    const double vp = 3.14159265358979323846 / 6.0 * cfg.diameter * cfg.diameter * cfg.diameter;
    if (!graded) {
      const double n = (1.0 - cfg.porosity) * cfg.box_width * cfg.box_width * cfg.box_height / vp;
      check(c, sp, "porosity", std::llround(n) >= 1, "leaves no particle in the box");
    }
  }

  // contact (SPEC §2.1)
  const MapView ct(c, section(top, "contact"),
                   {"kn_N_m", "ks_N_m", "stiffness_scale", "friction", "rolling_friction", "wall_friction",
                    "wall_rolling_friction"});
  cfg.contact.kn = ct.number("kn_N_m", 5.5e8);
  check(c, ct, "kn_N_m", cfg.contact.kn > 0.0, "must be > 0 [N/m]");
  cfg.contact.ks = ct.number("ks_N_m", 5.5e8);
  check(c, ct, "ks_N_m", cfg.contact.ks >= 0.0, "must be >= 0 [N/m]");
  cfg.stiffness_scale = ct.number("stiffness_scale", 1.0);
  check(c, ct, "stiffness_scale", cfg.stiffness_scale > 0.0 && cfg.stiffness_scale <= 1.0,
        "must be in (0, 1] (a softer contact than kn_N_m, ks_N_m; the time step grows as 1/sqrt(scale))");
  cfg.contact.mu = ct.number("friction", 0.5);
  check(c, ct, "friction", cfg.contact.mu >= 0.0, "must be >= 0");
  cfg.contact.mu_roll = ct.number("rolling_friction", 0.1);
  check(c, ct, "rolling_friction", cfg.contact.mu_roll >= 0.0, "must be >= 0");
  cfg.contact.rolling = true;
  cfg.wall_friction = ct.number("wall_friction", 0.0);
  check(c, ct, "wall_friction", cfg.wall_friction >= 0.0, "must be >= 0");
  cfg.wall_rolling_friction = ct.number("wall_rolling_friction", 0.0);
  check(c, ct, "wall_rolling_friction", cfg.wall_rolling_friction >= 0.0, "must be >= 0");

  // dynamics
  const MapView dy(c, section(top, "dynamics"), {"local_damping", "gravity_m_s2", "dt_safety"});
  cfg.local_damping = dy.number("local_damping", 0.7);
  check(c, dy, "local_damping", cfg.local_damping >= 0.0 && cfg.local_damping < 1.0, "must be in [0, 1)");
  cfg.gravity = dy.number("gravity_m_s2", 9.81);
  check(c, dy, "gravity_m_s2", cfg.gravity >= 0.0, "must be >= 0 [m/s^2] (acts along -z)");
  cfg.dt_safety = dy.number("dt_safety", 0.3);
  check(c, dy, "dt_safety", cfg.dt_safety > 0.0 && cfg.dt_safety <= 0.5, "must be in (0, 0.5]");

  // compression
  const MapView cp(c, section(top, "compression"),
                   {"platen_velocity_mm_s", "ramp_mm", "min_velocity_fraction", "friction", "rolling_friction",
                    "jam_stress_factor"});
  cfg.compress_velocity = cp.number("platen_velocity_mm_s", 500.0) * 1e-3;
  check(c, cp, "platen_velocity_mm_s", cfg.compress_velocity > 0.0, "must be > 0 [mm/s]");
  cfg.compress_ramp = cp.number("ramp_mm", 5.0) * 1e-3;
  check(c, cp, "ramp_mm", cfg.compress_ramp > 0.0, "must be > 0 [mm]");
  cfg.compress_min_fraction = cp.number("min_velocity_fraction", 0.05);
  check(c, cp, "min_velocity_fraction", cfg.compress_min_fraction > 0.0 && cfg.compress_min_fraction <= 1.0,
        "must be in (0, 1]");
  cfg.compress_friction = cp.number("friction", shear::ShearConfig{}.compress_friction);
  check(c, cp, "friction", cfg.compress_friction >= 0.0, "must be >= 0");
  cfg.compress_rolling_friction = cp.number("rolling_friction", 0.0);
  check(c, cp, "rolling_friction", cfg.compress_rolling_friction >= 0.0, "must be >= 0");
  cfg.compress_jam_stress_factor = cp.number("jam_stress_factor", shear::ShearConfig{}.compress_jam_stress_factor);
  check(c, cp, "jam_stress_factor", cfg.compress_jam_stress_factor > 1.0, "must be > 1");

  // consolidation
  const MapView co(c, section(top, "consolidation"),
                   {"ufr_target", "stress_tolerance", "max_steps", "check_every_steps"});
  cfg.ufr_target = co.number("ufr_target", 1e-5);
  check(c, co, "ufr_target", cfg.ufr_target > 0.0, "must be > 0");
  cfg.stress_tolerance = co.number("stress_tolerance", 0.005);
  check(c, co, "stress_tolerance", cfg.stress_tolerance > 0.0 && cfg.stress_tolerance < 1.0, "must be in (0, 1)");
  cfg.consolidation_max_steps = co.integer("max_steps", 5000000);
  check(c, co, "max_steps", cfg.consolidation_max_steps >= 1, "must be >= 1");
  cfg.check_every = co.integer("check_every_steps", 200);
  check(c, co, "check_every_steps", cfg.check_every >= 1, "must be >= 1");

  // servo
  const MapView sv(c, section(top, "servo"), {"alpha", "max_velocity_mm_s", "integral_gain"});
  cfg.servo_alpha = sv.number("alpha", 0.5);
  check(c, sv, "alpha", cfg.servo_alpha > 0.0 && cfg.servo_alpha < 1.0, "must be in (0, 1)");
  cfg.servo_max_velocity = sv.number("max_velocity_mm_s", 100.0) * 1e-3;
  check(c, sv, "max_velocity_mm_s", cfg.servo_max_velocity > 0.0, "must be > 0 [mm/s]");
  cfg.servo_integral = sv.number("integral_gain", 1e-3);
  check(c, sv, "integral_gain", cfg.servo_integral >= 0.0 && cfg.servo_integral < 0.1, "must be in [0, 0.1)");

  // shear
  const MapView sh(c, section(top, "shear"),
                   {"velocity_mm_s", "displacement_mm", "ramp_mm", "flap_length_mm", "local_damping",
                    "damping_frame", "contact_damping_ratio"});
  cfg.shear_damping_frame = sh.text("damping_frame", "box_halves");
  check(c, sh, "damping_frame", cfg.shear_damping_frame == "box_halves" || cfg.shear_damping_frame == "absolute",
        "must be box_halves (local damping on velocities relative to the box half holding the particle) or "
        "absolute (PFC: on absolute velocities)");
  cfg.shear_local_damping = sh.number("local_damping", 0.7);
  check(c, sh, "local_damping", cfg.shear_local_damping >= 0.0 && cfg.shear_local_damping < 1.0, "must be in [0, 1)");
  cfg.shear_contact_damping = sh.number("contact_damping_ratio", 0.0);
  check(c, sh, "contact_damping_ratio", cfg.shear_contact_damping >= 0.0 && cfg.shear_contact_damping < 1.0,
        "must be in [0, 1) (fraction of critical damping)");
  cfg.shear_velocity = sh.number("velocity_mm_s", 50.0) * 1e-3;
  check(c, sh, "velocity_mm_s", cfg.shear_velocity > 0.0, "must be > 0 [mm/s]");
  cfg.shear_displacement = sh.number("displacement_mm", 17.6) * 1e-3;
  check(c, sh, "displacement_mm", cfg.shear_displacement > 0.0 && cfg.shear_displacement <= 0.5 * cfg.box_width,
        "must be in (0, box.width_mm / 2]");
  cfg.shear_ramp = sh.number("ramp_mm", std::min(0.5, 0.5e3 * cfg.shear_displacement)) * 1e-3;
  check(c, sh, "ramp_mm", cfg.shear_ramp >= 0.0 && cfg.shear_ramp <= cfg.shear_displacement,
        "must be in [0, shear.displacement_mm] (0 = the full velocity from the first step)");
  cfg.flap_length = sh.number("flap_length_mm", 0.0) * 1e-3;
  if (sh.find("flap_length_mm") && !sh.find("flap_length_mm")->node.IsNull())
    check(c, sh, "flap_length_mm", cfg.flap_length >= cfg.shear_displacement + dmax,
          "must be >= shear.displacement_mm + the largest particle diameter, so the opening stays covered");
  else
    cfg.flap_length = std::max(0.020, cfg.shear_displacement + 2.0 * dmax);

  // crushing
  const MapView cr(c, section(top, "crushing"),
                   {"unbreakable", "q0_MPa", "weibull_modulus", "d0_mm", "d_lim_mm", "deterministic", "seed",
                    "check_every_steps", "growth_ms", "growth_ramp", "growth_pause_stress_ratio",
                    "inertial_mass_scaling"},
                   {{"growth_steps", "use crushing.growth_ms, the growth duration in milliseconds of simulated time "
                                     "(steps x dt; e.g. 100000 steps at dt 7.5e-8 s = 7.5 ms; docs/shear.md)"}});
  auto flag = [&](const MapView& m, const char* key, bool def) {
    const Value* v = m.find(key);
    return v && !v->node.IsNull() ? as_bool(c, *v) : def;
  };
  cfg.unbreakable = flag(cr, "unbreakable", true);
  CrushParams& crp = cfg.crushing;
  crp.strength.q0 = cr.number("q0_MPa", 5.5) * 1e6;
  check(c, cr, "q0_MPa", crp.strength.q0 > 0.0, "must be > 0 [MPa]");
  crp.strength.m = cr.number("weibull_modulus", 3.3);
  check(c, cr, "weibull_modulus", crp.strength.m > 0.0, "must be > 0");
  crp.strength.d0 = cr.number("d0_mm", 3.0) * 1e-3;
  check(c, cr, "d0_mm", crp.strength.d0 > 0.0, "must be > 0 [mm]");
  crp.d_lim = cr.number("d_lim_mm", 1.0) * 1e-3;
  check(c, cr, "d_lim_mm", crp.d_lim >= 0.0, "must be >= 0 [mm]");
  crp.strength.deterministic = flag(cr, "deterministic", false);
  {
    const std::int64_t s = cr.integer("seed", static_cast<std::int64_t>(cfg.seed));
    check(c, cr, "seed", s >= 0, "must be >= 0");
    crp.seed = static_cast<std::uint64_t>(s);
  }
  crp.check_every = cr.integer("check_every_steps", 1);
  check(c, cr, "check_every_steps", crp.check_every >= 1, "must be >= 1");
  const double growth_ms = cr.number("growth_ms", 7.5);
  check(c, cr, "growth_ms", growth_ms > 0.0, "must be > 0 [ms]");
  cfg.growth_time = growth_ms * 1e-3;
  const double pause = cr.number("growth_pause_stress_ratio", 5.0);
  check(c, cr, "growth_pause_stress_ratio", pause > 0.0, "must be > 0 (multiple of axial_stress_kPa)");
  crp.growth_stress_limit = pause * cfg.axial_stress;
  std::string ramp = "smoothstep";
  if (const Value* v = cr.find("growth_ramp"); v && !v->node.IsNull()) ramp = as_string(c, *v);
  check(c, cr, "growth_ramp", ramp == "smoothstep" || ramp == "linear", "must be smoothstep or linear");
  crp.ramp = ramp == "linear" ? GrowthRamp::linear : GrowthRamp::smoothstep;
  crp.inertial_mass_scaling = flag(cr, "inertial_mass_scaling", true);

  // output
  const MapView op(c, section(top, "output"), {"series_every_mm", "snapshots_mm"});
  cfg.series_every = op.number("series_every_mm", 0.05) * 1e-3;
  check(c, op, "series_every_mm", cfg.series_every > 0.0, "must be > 0 [mm]");
  if (const Value* v = op.find("snapshots_mm")) {
    cfg.snapshots.clear();
    if (!v->node.IsNull()) {
      if (!v->node.IsSequence()) c.fail(v->mark, v->path, "expected a list of shear displacements [mm]");
      for (std::size_t k = 0; k < v->node.size(); ++k) {
        const Value e = element(*v, k);
        const double u = as_number(c, e) * 1e-3;
        if (!(u >= 0.0 && u <= cfg.shear_displacement + 1e-12))
          c.fail(e.mark, e.path, "must be in [0, shear.displacement_mm]");
        if (!cfg.snapshots.empty() && !(u > cfg.snapshots.back())) c.fail(e.mark, e.path, "must be ascending");
        cfg.snapshots.push_back(u);
      }
    }
  } else {
    cfg.snapshots = {0.0, 0.5 * cfg.shear_displacement, cfg.shear_displacement};
  }

  // run
  const MapView rn(c, section(top, "run"),
                   {"checkpoint_interval_s", "rebuild_every_steps", "instability_speed_m_s", "progress_every_percent"});
  cfg.checkpoint_interval = rn.number("checkpoint_interval_s", 600.0);
  check(c, rn, "checkpoint_interval_s", cfg.checkpoint_interval >= 0.0, "must be >= 0 [s] (0 = at every chance)");
  cfg.rebuild_every = rn.integer("rebuild_every_steps", 20000);
  check(c, rn, "rebuild_every_steps", cfg.rebuild_every >= 1, "must be >= 1");
  cfg.instability_speed = rn.number("instability_speed_m_s", 10.0);
  check(c, rn, "instability_speed_m_s", cfg.instability_speed > 0.0, "must be > 0 [m/s]");
  cfg.progress_percent = rn.number("progress_every_percent", 5.0);
  check(c, rn, "progress_every_percent", cfg.progress_percent > 0.0 && cfg.progress_percent <= 100.0,
        "must be in (0, 100]");

  // resolved, in config units
  json snaps = json::array();
  for (double u : cfg.snapshots) snaps.push_back(u * 1e3);
  out = json::object();
  out["description"] = cfg.description;
  out["seed"] = cfg.seed;
  out["axial_stress_kPa"] = cfg.axial_stress * 1e-3;
  out["box"] = {{"width_mm", cfg.box_width * 1e3}, {"height_mm", cfg.box_height * 1e3}};
  json spo = {{"porosity", cfg.porosity}};
  if (graded) spo["gradation"] = grad_out;
  else spo["diameter_mm"] = cfg.diameter * 1e3;
  spo["gaussian_sigma_fraction"] = cfg.gaussian_sigma_fraction;
  spo["density_kg_m3"] = cfg.density;
  spo["loose_porosity"] = cfg.loose_porosity;
  spo["placement_attempts"] = cfg.placement_attempts;
  out["specimen"] = spo;
  out["contact"] = {{"kn_N_m", cfg.contact.kn},
                    {"ks_N_m", cfg.contact.ks},
                    {"stiffness_scale", cfg.stiffness_scale},
                    {"friction", cfg.contact.mu},
                    {"rolling_friction", cfg.contact.mu_roll},
                    {"wall_friction", cfg.wall_friction},
                    {"wall_rolling_friction", cfg.wall_rolling_friction}};
  out["dynamics"] = {{"local_damping", cfg.local_damping}, {"gravity_m_s2", cfg.gravity}, {"dt_safety", cfg.dt_safety}};
  out["compression"] = {{"platen_velocity_mm_s", cfg.compress_velocity * 1e3},
                        {"ramp_mm", cfg.compress_ramp * 1e3},
                        {"min_velocity_fraction", cfg.compress_min_fraction},
                        {"friction", cfg.compress_friction},
                        {"rolling_friction", cfg.compress_rolling_friction},
                        {"jam_stress_factor", cfg.compress_jam_stress_factor}};
  out["consolidation"] = {{"ufr_target", cfg.ufr_target},
                          {"stress_tolerance", cfg.stress_tolerance},
                          {"max_steps", cfg.consolidation_max_steps},
                          {"check_every_steps", cfg.check_every}};
  out["servo"] = {{"alpha", cfg.servo_alpha},
                  {"max_velocity_mm_s", cfg.servo_max_velocity * 1e3},
                  {"integral_gain", cfg.servo_integral}};
  out["shear"] = {{"velocity_mm_s", cfg.shear_velocity * 1e3},
                  {"displacement_mm", cfg.shear_displacement * 1e3},
                  {"ramp_mm", cfg.shear_ramp * 1e3},
                  {"flap_length_mm", cfg.flap_length * 1e3},
                  {"local_damping", cfg.shear_local_damping},
                  {"damping_frame", cfg.shear_damping_frame},
                  {"contact_damping_ratio", cfg.shear_contact_damping}};
  out["crushing"] = {{"unbreakable", cfg.unbreakable},
                     {"q0_MPa", crp.strength.q0 * 1e-6},
                     {"weibull_modulus", crp.strength.m},
                     {"d0_mm", crp.strength.d0 * 1e3},
                     {"d_lim_mm", crp.d_lim * 1e3},
                     {"deterministic", crp.strength.deterministic},
                     {"seed", crp.seed},
                     {"check_every_steps", crp.check_every},
                     {"growth_ms", growth_ms},
                     {"growth_ramp", ramp},
                     {"growth_pause_stress_ratio", pause},
                     {"inertial_mass_scaling", crp.inertial_mass_scaling}};
  out["output"] = {{"series_every_mm", cfg.series_every * 1e3}, {"snapshots_mm", snaps}};
  out["run"] = {{"checkpoint_interval_s", cfg.checkpoint_interval},
                {"rebuild_every_steps", cfg.rebuild_every},
                {"instability_speed_m_s", cfg.instability_speed},
                {"progress_every_percent", cfg.progress_percent}};
  return cfg;
}

}  // namespace

LoadedShearConfig parse_shear_config(const std::string& text, const std::string& name) {
  const Ctx c(name, [](const std::string& m) { throw ConfigError(m); });
  const YAML::Node root = load_one_document(c, text);
  LoadedShearConfig out;
  try {
    out.cfg = build(root, c, out.resolved);
  } catch (const ConfigError&) {
    throw;
  } catch (const YAML::Exception& e) {
    c.fail(e.mark, "", e.msg);
  }
  return out;
}

LoadedShearConfig load_shear_config(const std::string& path) {
  return parse_shear_config(read_input_file(path, "run config", [](const std::string& m) { throw ConfigError(m); }),
                            path);
}

LoadedShearConfig shear_config_from_json(const json& resolved, const std::string& name) {
  LoadedShearConfig l = parse_shear_config(resolved.dump(), name);
  return l;
}

ConfigDifference first_difference(const json& a, const json& b, const std::string& prefix) {
  if (a == b) return {};
  if (!a.is_object() || !b.is_object()) return {prefix, a, b};
  for (auto it = a.begin(); it != a.end(); ++it) {
    const std::string key = join(prefix, it.key());
    if (!b.contains(it.key())) return {key, it.value(), nullptr};
    ConfigDifference d = first_difference(it.value(), b[it.key()], key);
    if (!d.key.empty()) return d;
  }
  for (auto it = b.begin(); it != b.end(); ++it)
    if (!a.contains(it.key())) return {join(prefix, it.key()), nullptr, it.value()};
  return {};
}

std::string value_text(const json& v) {
  if (v.is_null()) return "absent";
  std::string t = v.dump();
  // the resolved 50.0 as the config writes it, 50
  if (v.is_number_float() && t.size() > 2 && t.compare(t.size() - 2, 2, ".0") == 0) t.resize(t.size() - 2);
  return t;
}

std::string prepare_mismatch(const json& a, const json& b) {
  for (const char* key : {"seed", "axial_stress_kPa", "box", "specimen", "contact", "dynamics", "compression",
                          "consolidation", "servo"}) {
    const ConfigDifference d =
        first_difference(a.contains(key) ? a[key] : json(), b.contains(key) ? b[key] : json(), key);
    if (!d.key.empty()) return d.key;
  }
  return {};
}

}  // namespace crushbox
