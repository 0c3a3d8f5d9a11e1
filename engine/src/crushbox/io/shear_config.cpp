#include "crushbox/io/shear_config.hpp"
#include "crushbox/io/yaml_checked.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <variant>
#include <vector>

namespace crushbox {

namespace {

using json = nlohmann::ordered_json;
using namespace yaml_checked;
using shear::ShearConfig;

// ------------------------------------------------------------------ the key table
// Every run-config key is one row of sections() below: its name (unit suffix), the
// ShearConfig member it sets, the unit conversion, the default, the allowed range, the source
// and a one-line doc. The parser, the defaults, the resolved echo, `crushbox keys` (and
// through it docs/shear.md, docs/parameters.md and workflow/schemas/engine_keys.json) all
// read these rows.

// A config unit and its conversion to SI. Both factors are written out: the resolved config
// turns a value back with from_si, and x·to_si·from_si is not always x in floating point.
struct Unit {
  const char* doc;      // as the docs write it
  const char* message;  // in error messages ("" = none)
  double to_si, from_si;
};
constexpr Unit kNone{"–", "", 1.0, 1.0};
constexpr Unit kMm{"mm", "mm", 1e-3, 1e3};
constexpr Unit kMmPerS{"mm/s", "mm/s", 1e-3, 1e3};
constexpr Unit kKPa{"kPa", "kPa", 1e3, 1e-3};
constexpr Unit kMPa{"MPa", "MPa", 1e6, 1e-6};
constexpr Unit kMs{"ms", "ms", 1e-3, 1e3};
constexpr Unit kNPerM{"N/m", "N/m", 1.0, 1.0};
constexpr Unit kKgPerM3{"kg/m³", "kg/m^3", 1.0, 1.0};
constexpr Unit kMPerS2{"m/s²", "m/s^2", 1.0, 1.0};
constexpr Unit kMPerS{"m/s", "m/s", 1.0, 1.0};
constexpr Unit kWallS{"s (wall clock)", "s", 1.0, 1.0};
constexpr Unit kPercent{"%", "%", 1.0, 1.0};

enum class Source { none, paper, spec, decided };
const char* source_tag(Source s) {
  switch (s) {
    case Source::paper: return "[paper]";
    case Source::spec: return "[SPEC]";
    case Source::decided: return "[decided]";
    default: return "";
  }
}

using SiOf = double (*)(const ShearConfig&);

// One end of a range: a constant in config units, or a value of other keys in SI.
struct Bound {
  bool set = false;
  double value = 0.0;
  bool inclusive = false;
  SiOf of = nullptr;
  const char* name = nullptr;  // what `of` is, for messages and docs
};
struct Range {
  Bound lo, hi;
  const char* note = "";  // appended to the error message
};
constexpr Bound at(double v, bool inclusive) { return {true, v, inclusive, nullptr, nullptr}; }
Range gt(double v, const char* note = "") { return {at(v, false), {}, note}; }
Range ge(double v, const char* note = "") { return {at(v, true), {}, note}; }
// in(lo, hi) with '(' or '[' and ')' or ']' spelled out as in the message
Range in_oo(double lo, double hi) { return {at(lo, false), at(hi, false)}; }
Range in_oc(double lo, double hi, const char* note = "") { return {at(lo, false), at(hi, true), note}; }
Range in_co(double lo, double hi, const char* note = "") { return {at(lo, true), at(hi, false), note}; }

// A default: a constant in config units, or one that follows from keys read before it
// (in config units, or in SI where the old parser computed it in SI).
struct Default {
  double value = 0.0;
  const char* text = nullptr;  // docs, for one that is not a constant
  SiOf config_units_of = nullptr;
  SiOf si_of = nullptr;
  std::int64_t (*integer_of)(const ShearConfig&) = nullptr;
};
Default def(double v) { return {v}; }

// What a row sets. A choice stores the index of its spelling in an enum member.
using Num = double& (*)(ShearConfig&);
using Int = std::int64_t& (*)(ShearConfig&);
using Seed = std::uint64_t& (*)(ShearConfig&);
using Flag = bool& (*)(ShearConfig&);
using Text = std::string& (*)(ShearConfig&);
struct Choice {
  std::vector<const char*> names, meanings;  // meanings: for the error message, may be empty
  void (*set)(ShearConfig&, int);
};
// A structured value with its own parser, which writes its resolved form itself.
struct Custom {
  void (*parse)(const MapView&, ShearConfig&, json& section_out);
  const char* columns[2];  // keys of each row of a list of mappings (docs, engine_keys.json)
};
using Field = std::variant<Num, Int, Seed, Flag, Text, Choice, Custom>;

struct Key {
  const char* name;
  Field field;
  Unit unit;
  Default dflt;
  Range range;
  Source source;
  const char* doc;
  // The resolved config shows the value as written rather than the SI value converted back
  // (they can differ in the last bit; resolved configs already stored keep the written one).
  bool echo_given = false;
  bool (*echoed)(const ShearConfig&) = nullptr;  // resolved only where this holds
  const char* unit_doc = nullptr;          // docs, for a Custom value
};

Key given(Key k) {
  k.echo_given = true;
  return k;
}

struct Section {
  const char* name;   // "" for the top level
  const char* title;  // docs heading after the name
  std::vector<Key> keys;
  std::vector<Retired> retired = {};
  // Checks across keys: before the rows (pre) and after them (post).
  void (*pre)(const MapView&, const ShearConfig&) = nullptr;
  void (*post)(const MapView&, ShearConfig&) = nullptr;
};

#define CB_FIELD(member) (+[](ShearConfig& c) -> auto& { return c.member; })

// A choice stored as an enum member whose enumerators are in the order of `names`.
#define CB_CHOICE(member, names, meanings)                                                       \
  (Choice{names, meanings, [](ShearConfig& c, int k) { c.member = static_cast<decltype(c.member)>(k); }})

void parse_gradation(const MapView& sp, ShearConfig& cfg, json& out);
void parse_snapshots(const MapView& op, ShearConfig& cfg, json& out);
void check_specimen_pre(const MapView& sp, const ShearConfig& cfg);
void check_specimen_post(const MapView& sp, ShearConfig& cfg);

const std::vector<Section>& sections() {
  using S = Source;
  static const std::vector<Section> table = [] {
    std::vector<Section> t;
    t.push_back({"", "top level",
                 {{"description", CB_FIELD(description), kNone, {0.0, "\"\""}, {}, S::none, "free text"},
                  {"seed", CB_FIELD(seed), kNone, def(1), ge(0), S::none,
                   "seeds the std::mt19937_64 of the specimen (sizes, positions)"},
                  {"axial_stress_kPa", CB_FIELD(axial_stress), kKPa, def(150), gt(0), S::paper,
                   "σ_target on the platen: 150/200/250/300 (validation 100/200/300)"}}});
    t.push_back({"box", "",
                 {{"width_mm", CB_FIELD(box_width), kMm, def(88), gt(0), S::paper, "W, plan W × W"},
                  {"height_mm", CB_FIELD(box_height), kMm, def(56), gt(0), S::paper, "H, split at H/2 (no gap)"}}});
    t.push_back(
        {"specimen", "",
         {{"porosity", CB_FIELD(porosity), kNone, def(0.455), in_oo(0, 1), S::paper,
           "sets the count N = round((1 − n)·W²H / V_p) → 3,611 for 5 mm spheres; at least 0.36 (random close "
           "packing of equal spheres; 0.2 with a gradation)"},
          {"gradation", Custom{parse_gradation, {"size_mm", "percent_passing"}}, kNone, {0.0, "none"}, {}, S::spec,
           "§1: sieve table by mass, instead of `diameter_mm`, any order; the smallest sieve passes 0 %, the "
           "largest 100 %",
           false, nullptr, "list of `{size_mm, percent_passing}`"},
          {"diameter_mm", CB_FIELD(diameter), kMm, def(5.0), gt(0), S::paper,
           "monodisperse diameter; at most H/4 and W/4", false,
           [](const ShearConfig& c) { return c.gradation.empty(); }},
          {"gaussian_sigma_fraction", CB_FIELD(gaussian_sigma_fraction), kNone, def(0.25), gt(0), S::decided,
           "σ of the Gaussian inside each sieve interval, as a fraction of the interval width, centred in the "
           "interval and truncated to it (\"Gaussian distribution between partitions\")"},
          {"density_kg_m3", CB_FIELD(density), kKgPerM3, def(2650), gt(0), S::paper, "particle density"},
          {"loose_porosity", CB_FIELD(loose_porosity), kNone, def(0.7),
           {{true, 0.0, false, [](const ShearConfig& c) { return c.porosity; }, "porosity"},
            at(1, false),
            ": the specimen is placed loosely, then compressed"},
           S::decided,
           "porosity of the taller placement space; at least 0.62, because random sequential placement jams near "
           "a solid fraction of 0.38"},
          {"placement_attempts", CB_FIELD(placement_attempts), kNone, def(200000), ge(1), S::decided,
           "random tries per particle before the run fails"}},
         {},
         check_specimen_pre,
         check_specimen_post});
    t.push_back(
        {"contact", "(the engine's rolling-resistance linear law, docs/spec.md §2.1)",
         {{"kn_N_m", CB_FIELD(contact.kn), kNPerM, def(5.5e8), gt(0), S::paper, "normal contact stiffness"},
          {"ks_N_m", CB_FIELD(contact.ks), kNPerM, def(5.5e8), ge(0), S::paper, "tangential contact stiffness"},
          {"stiffness_scale", CB_FIELD(stiffness_scale), kNone, def(1.0),
           in_oc(0, 1, " (a softer contact than kn_N_m, ks_N_m; the time step grows as 1/sqrt(scale))"),
           S::decided,
           "multiplies `kn_N_m` and `ks_N_m` in the run; the time step follows as 1/√scale. A profile may "
           "soften only where the ensemble test passes (docs/protocol.md §4, \"Stiffness by ensemble\"). Part of "
           "the prepared state, which a shear may soften but not stiffen (docs/shear.md, \"Softening a prepared "
           "specimen\")"},
          {"friction", CB_FIELD(contact.mu), kNone, def(0.5), ge(0), S::spec, "particle–particle sliding friction"},
          {"rolling_friction", CB_FIELD(contact.mu_roll), kNone, def(0.1), ge(0), S::paper,
           "μr, particle–particle rolling friction"},
          {"wall_friction", CB_FIELD(wall_friction), kNone, def(0.0), ge(0), S::spec, "smooth walls"},
          {"wall_rolling_friction", CB_FIELD(wall_rolling_friction), kNone, def(0.0), ge(0), S::decided,
           "smooth walls carry no rolling moment either"}}});
    t.push_back(
        {"dynamics", "",
         {{"local_damping", CB_FIELD(local_damping), kNone, def(0.7), in_co(0, 1), S::spec,
           "PFC local damping α while preparing (the quasi-static value)"},
          {"gravity_m_s2", CB_FIELD(gravity), kMPerS2, def(9.81), ge(0, " (acts along -z)"), S::decided,
           "gravity along −z in every stage"},
          {"dt_safety", CB_FIELD(dt_safety), kNone, def(0.3), in_oc(0, 0.5), S::decided,
           "dt = dt_safety × the engine's single-spring critical step (the rotational one is the smaller; why: "
           "docs/shear.md)"}}});
    t.push_back(
        {"compression", "(the platen pushes the loose specimen down to the box height)",
         {{"platen_velocity_mm_s", CB_FIELD(compress_velocity), kMmPerS, def(500), gt(0), S::decided,
           "fast: the specimen is consolidated afterwards"},
          {"ramp_mm", CB_FIELD(compress_ramp), kMm, def(5), gt(0), S::decided,
           "the platen slows down linearly over this last distance above H …"},
          {"min_velocity_fraction", CB_FIELD(compress_min_fraction), kNone, def(0.05), in_oc(0, 1), S::decided,
           "… to this fraction of its velocity"},
          {"friction", CB_FIELD(compress_friction), kNone, def(0.25), ge(0), S::decided,
           "(calibrated) particle sliding friction while compressing: the packing jams near the target porosity "
           "everywhere at once (why: docs/shear.md); the specimen's friction is restored when the platen reaches H"},
          {"rolling_friction", CB_FIELD(compress_rolling_friction), kNone, def(0.0), ge(0), S::decided,
           "the same for μr"},
          {"jam_stress_factor", CB_FIELD(compress_jam_stress_factor), kNone, def(100), gt(1), S::decided,
           "inside the ramp, compression also ends once the platen stress exceeds this × the axial stress: the "
           "packing jammed above H (why: docs/shear.md)"}}});
    t.push_back(
        {"consolidation", "(servo holds the axial stress)",
         {{"ufr_target", CB_FIELD(ufr_target), kNone, def(1e-5), gt(0), S::paper,
           "unbalanced-force ratio at the end (docs/shear.md, Protocol)"},
          {"stress_tolerance", CB_FIELD(stress_tolerance), kNone, def(0.005), in_oo(0, 1), S::decided,
           "and |σ − σ_target| / σ_target at most this at the same check"},
          {"max_steps", CB_FIELD(consolidation_max_steps), kNone, def(5000000), ge(1), S::decided,
           "a clear failure (exit 1, last good state kept) instead of an endless run"},
          {"check_every_steps", CB_FIELD(check_every), kNone, def(200), ge(1), S::decided,
           "steps between checks (contact records, UFR, instability); also the interval of the prepare series"}}});
    t.push_back(
        {"servo", "",
         {{"alpha", CB_FIELD(servo_alpha), kNone, def(0.5), in_oo(0, 1), S::decided,
           "PFC-style gain factor (docs/shear.md, Servo)"},
          {"max_velocity_mm_s", CB_FIELD(servo_max_velocity), kMmPerS, def(100), gt(0), S::decided,
           "velocity clip of the platen"},
          {"integral_gain", CB_FIELD(servo_integral), kNone, def(1e-3), in_co(0, 0.1), S::decided,
           "integral gain β per step (docs/shear.md, Servo; 0 = proportional only): without it the platen lags "
           "dilation by a steady error"}}});
    const SiOf displacement = [](const ShearConfig& c) { return c.shear_displacement; };
    t.push_back(
        {"shear", "",
         {{"velocity_mm_s", CB_FIELD(shear_velocity), kMmPerS, def(50), gt(0), S::spec,
           "keeps the inertial number I = (v/H)·d·√(ρ/σ) ≤ 1e-3 (why: docs/shear.md)"},
          {"displacement_mm", CB_FIELD(shear_displacement), kMm, def(17.6),
           {at(0, false), {true, 0.0, true, [](const ShearConfig& c) { return 0.5 * c.box_width; },
                           "box.width_mm / 2"}},
           S::paper, "20 % of the width; at most W/2"},
          {"ramp_mm", CB_FIELD(shear_ramp), kMm,
           {0.0, "min(0.5, displacement/2)",
            [](const ShearConfig& c) { return std::min(0.5, 0.5e3 * c.shear_displacement); }},
           {at(0, true), {true, 0.0, true, displacement, "shear.displacement_mm"},
            " (0 = the full velocity from the first step)"},
           S::decided,
           "the smooth start: the upper box's velocity ramps from 0 to `velocity_mm_s` while this displacement "
           "is imposed (smoothstep in time; why: docs/shear.md, the study: docs/protocol.md §2); 0 = the impulsive "
           "start"},
          {"flap_length_mm", CB_FIELD(flap_length), kMm,
           {0.0, "max(20, displacement + 2·d_max)", nullptr,
            [](const ShearConfig& c) { return std::max(0.020, c.shear_displacement + 2.0 * c.max_diameter()); }},
           {{true, 0.0, true, [](const ShearConfig& c) { return c.shear_displacement + c.max_diameter(); },
             "shear.displacement_mm + the largest particle diameter"},
            {},
            ", so the opening stays covered"},
           S::decided, "flaps over the opening; part of the walls since `prepare`, so the state file fixes it"},
          {"local_damping", CB_FIELD(shear_local_damping), kNone, def(0.7), in_co(0, 1), S::spec,
           "PFC local damping α while shearing (`dynamics.local_damping` is the preparation's; why: docs/shear.md)"},
          {"crush_damping", CB_FIELD(shear_crush_damping), kNone,
           {0.0, "`shear.local_damping`", nullptr, [](const ShearConfig& c) { return c.shear_local_damping; }},
           in_co(0, 1), S::decided,
           "local damping α of the crushing zone while shearing: the growing children and every particle "
           "listed as their neighbour; elsewhere `shear.local_damping` acts (why: docs/protocol.md §4)"},
          {"damping_frame",
           CB_CHOICE(shear_damping_frame, (std::vector<const char*>{"box_halves", "absolute", "layers"}),
                     (std::vector<const char*>{
                         "local damping on velocities relative to the box half holding the particle",
                         "PFC: on absolute velocities",
                         "on velocity and spin relative to the means of the particle's horizontal layer"})),
           kNone, {0.0, "`box_halves`"}, {}, S::decided,
           "(departs from docs/spec.md §2.1) `box_halves`: local damping acts on the velocity relative to the box half "
           "that holds the particle's centre; `absolute` is PFC's form, which drags the translating upper half "
           "(\"Damping while shearing\"); `layers`: relative to the measured mean flow of the particle's layer "
           "(shear.damping_layer_mm), which leaves the shear band's mean flow undamped (docs/protocol.md §4)"},
          {"damping_layer_mm", CB_FIELD(shear_damping_layer), kMm, def(5.0), gt(0), S::decided,
           "layer thickness of `damping_frame: layers` (one mean diameter of the paper's specimen)"},
          {"contact_damping_ratio", CB_FIELD(shear_contact_damping), kNone, def(0.0),
           in_co(0, 1, " (fraction of critical damping)"), S::decided,
           "contact dashpots (fraction of critical damping, normal and tangential) while shearing; 0 = none"}}});
    t.push_back(
        {"crushing", "(docs/spec.md §2.2–2.3; shear stage only, `core/fragment_replacement.*`)",
         {{"unbreakable", CB_FIELD(unbreakable), kNone, def(1), {}, S::paper,
           "the unbreakable group; `false` switches crushing on (the workflow's group name sets it)"},
          {"q0_MPa", CB_FIELD(crushing.strength.q0), kMPa, def(5.5), gt(0), S::paper,
           "characteristic strength (groups 3.0, 3.75, 4.5, 5.0, 5.5)"},
          {"weibull_modulus", CB_FIELD(crushing.strength.m), kNone, def(3.3), gt(0), S::paper, "m"},
          {"d0_mm", CB_FIELD(crushing.strength.d0), kMm, def(3.0), gt(0), S::paper,
           "reference diameter of the size effect (d/d0)^(−3/m)"},
          {"d_lim_mm", CB_FIELD(crushing.d_lim), kMm, def(1.0), ge(0), S::paper,
           "(Table 1) no crushing at d ≤ d_lim (the text's ¼·d̄ would be 1.25)"},
          {"deterministic", CB_FIELD(crushing.strength.deterministic), kNone, def(0), {}, S::spec,
           "U = 1/e for every particle (eq. 2 literally)"},
          {"seed", CB_FIELD(crushing.seed), kNone,
           {0.0, "top-level `seed`", nullptr, nullptr,
            [](const ShearConfig& c) { return static_cast<std::int64_t>(c.seed); }},
           ge(0), S::decided,
           "strengths and fragment orientations are counter-based draws of (seed, particle id); the specimen "
           "seed gives every group at one axial stress the same draws (common random numbers)"},
          {"check_every_steps", CB_FIELD(crushing.check_every), kNone, def(1), ge(1), S::spec,
           "crush check every step"},
          given({"growth_ms", CB_FIELD(growth_time), kMs, def(7.5), gt(0), S::decided,
                 "duration of the children's radius ramp in simulated time, max(1, round(growth_ms/dt)) steps at "
                 "the shear stage's final dt (why: docs/shear.md)"}),
          {"growth_ramp",
           CB_CHOICE(crushing.ramp, (std::vector<const char*>{"smoothstep", "linear"}), {}), kNone,
           {0.0, "smoothstep"}, {}, S::decided, "the children's radius ramp; `linear` for sensitivity"},
          {"growth_pause_stress_ratio", CB_FIELD(growth_pause_stress_ratio), kNone, def(5),
           gt(0, " (multiple of axial_stress_kPa)"), S::decided,
           "a child advances its growth only while its mean stress −tr σ/3 ≤ this × `axial_stress_kPa` (why: "
           "docs/shear.md)"},
          {"inertial_mass_scaling", CB_FIELD(crushing.inertial_mass_scaling), kNone, def(1), {}, S::spec,
           "each child keeps its parent's inertial mass (mass_scale × 4 per generation), so the original "
           "particles set dt; `false`: physical inertia and a reduced dt (why: docs/shear.md)"}},
         {{"growth_steps", "use crushing.growth_ms, the growth duration in milliseconds of simulated time "
                           "(steps x dt; e.g. 100000 steps at dt 7.5e-8 s = 7.5 ms; docs/shear.md)"}}});
    t.push_back(
        {"output", "",
         {{"series_every_mm", CB_FIELD(series_every), kMm, def(0.05), gt(0), S::decided,
           "shear displacement between series rows"},
          {"snapshots_mm", Custom{parse_snapshots, {nullptr, nullptr}}, kMm, {0.0, "[0, D/2, D]"}, {}, S::paper,
           "shear displacements of the contact and particle snapshots, ascending, in [0, `shear.displacement_mm`] "
           "(the 0 mm one after the first shear step)"}}});
    t.push_back(
        {"run", "",
         {{"checkpoint_interval_s", CB_FIELD(checkpoint_interval), kWallS, def(600),
           ge(0, " (0 = at every chance)"), S::decided, "between checkpoints; 0 = at every forced rebuild"},
          {"rebuild_every_steps", CB_FIELD(rebuild_every), kNone, def(20000), ge(1), S::decided,
           "forced neighbour rebuild period: the only steps at which a checkpoint can be taken (see Determinism)"},
          {"instability_speed_m_s", CB_FIELD(instability_speed), kMPerS, def(10), gt(0), S::decided,
           "a particle faster than this is a blow-up"},
          {"progress_every_percent", CB_FIELD(progress_percent), kPercent, def(5), in_oc(0, 100), S::decided,
           "log line interval when stderr is not a terminal"}}});
    return t;
  }();
  return table;
}

#undef CB_FIELD
#undef CB_CHOICE

// ------------------------------------------------------------------ the generic parse and echo

std::string number_text(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  // 5.5e+08 -> 5.5e8, 1e-05 -> 1e-5
  const std::size_t e = s.find('e');
  if (e != std::string::npos) {
    std::string exp = s.substr(e + 1);
    const bool neg = exp[0] == '-';
    exp = exp.substr(1);
    while (exp.size() > 1 && exp[0] == '0') exp.erase(0, 1);
    s = s.substr(0, e + 1) + (neg ? "-" : "") + exp;
  }
  return s;
}

std::string bound_text(const Bound& b) { return b.of ? b.name : number_text(b.value); }

// "> 0", ">= 1", "in (0, 1]", "<= 0.5"
std::string range_text(const Range& r) {
  if (r.lo.set && r.hi.set)
    return "in " + std::string(r.lo.inclusive ? "[" : "(") + bound_text(r.lo) + ", " + bound_text(r.hi) +
           (r.hi.inclusive ? "]" : ")");
  if (r.lo.set) return std::string(r.lo.inclusive ? ">= " : "> ") + bound_text(r.lo);
  if (r.hi.set) return std::string(r.hi.inclusive ? "<= " : "< ") + bound_text(r.hi);
  return "";
}

// Checked on the SI value: a constant bound is converted, a bound from other keys is in SI.
void check_range(const MapView& m, const Key& k, double si, const ShearConfig& cfg) {
  const Range& r = k.range;
  auto value = [&](const Bound& b) { return b.of ? b.of(cfg) : b.value * k.unit.to_si; };
  bool ok = true;
  if (r.lo.set) ok = ok && (r.lo.inclusive ? si >= value(r.lo) : si > value(r.lo));
  if (r.hi.set) ok = ok && (r.hi.inclusive ? si <= value(r.hi) : si < value(r.hi));
  if (ok) return;
  std::string what = "must be " + range_text(r);
  const bool from_keys = r.lo.of || r.hi.of;
  if (*k.unit.message && !from_keys) what += std::string(" [") + k.unit.message + "]";
  m.check(k.name, false, what + r.note);
}

template <class... F>
struct Overload : F... {
  using F::operator()...;
};
template <class... F>
Overload(F...) -> Overload<F...>;

std::int64_t integer_value(const MapView& m, const Key& k, const ShearConfig& cfg) {
  if (const Value* v = m.given(k.name)) return as_integer(m.ctx(), *v);
  return k.dflt.integer_of ? k.dflt.integer_of(cfg) : static_cast<std::int64_t>(k.dflt.value);
}

void parse_key(const MapView& m, const Key& k, ShearConfig& cfg, json& out) {
  const Ctx& c = m.ctx();
  const Value* v = m.given(k.name);
  json shown;
  std::visit(
      Overload{
          [&](Num f) {
            double& x = f(cfg);
            double written = 0.0;  // in config units
            if (v) {
              written = as_number(c, *v);
              x = written * k.unit.to_si;
            } else if (k.dflt.si_of) {
              x = k.dflt.si_of(cfg);
            } else {
              written = k.dflt.config_units_of ? k.dflt.config_units_of(cfg) : k.dflt.value;
              x = written * k.unit.to_si;
            }
            check_range(m, k, x, cfg);
            shown = k.echo_given ? written : x * k.unit.from_si;
          },
          [&](Int f) {
            const std::int64_t i = integer_value(m, k, cfg);
            check_range(m, k, static_cast<double>(i), cfg);
            shown = f(cfg) = i;
          },
          [&](Seed f) {
            const std::int64_t i = integer_value(m, k, cfg);
            check_range(m, k, static_cast<double>(i), cfg);
            shown = f(cfg) = static_cast<std::uint64_t>(i);
          },
          [&](Flag f) { shown = f(cfg) = v ? as_bool(c, *v) : k.dflt.value != 0.0; },
          // a null text is an error, not the default: `description:` with nothing after it
          [&](Text f) {
            const Value* t = m.find(k.name);
            shown = f(cfg) = t ? as_string(c, *t) : std::string();
          },
          [&](const Choice& ch) {
            const std::string s = v ? as_string(c, *v) : ch.names[static_cast<std::size_t>(k.dflt.value)];
            const auto it = std::find(ch.names.begin(), ch.names.end(), s);
            if (it == ch.names.end()) {
              std::string what;
              for (std::size_t j = 0; j < ch.names.size(); ++j) {
                what += j == 0 ? "" : " or ";
                what += ch.names[j];
                if (j < ch.meanings.size()) what += std::string(" (") + ch.meanings[j] + ")";
              }
              m.check(k.name, false, "must be " + what);
            }
            ch.set(cfg, static_cast<int>(it - ch.names.begin()));
            shown = s;
          },
          [&](const Custom& cu) { cu.parse(m, cfg, out); }},
      k.field);
  if (!std::holds_alternative<Custom>(k.field) && (!k.echoed || k.echoed(cfg))) out[k.name] = shown;
}

std::vector<std::string> key_names(const Section& s, const std::vector<Section>* subsections = nullptr) {
  std::vector<std::string> names;
  for (const Key& k : s.keys) names.push_back(k.name);
  if (subsections)
    for (const Section& sub : *subsections)
      if (*sub.name) names.push_back(sub.name);
  return names;
}

// A section that may be absent (all defaults).
Value section(const MapView& top, const std::string& key) {
  if (const Value* v = top.find(key)) return *v;
  return {YAML::Node(YAML::NodeType::Null), top.self().mark, key};
}

// ------------------------------------------------------------------ values with their own parser

void parse_gradation(const MapView& sp, ShearConfig& cfg, json& out) {
  const Ctx& c = sp.ctx();
  const Value* grad = sp.given("gradation");
  if (!grad) return;
  if (!grad->node.IsSequence() || grad->node.size() < 2)
    c.fail(grad->mark, grad->path, "expected a sieve table: a list of at least 2 {size_mm, percent_passing}");
  std::vector<shear::SieveRow> rows;
  json rows_out = json::array();
  for (std::size_t k = 0; k < grad->node.size(); ++k) {
    const Value e = element(*grad, k);
    const MapView row(c, e, {"size_mm", "percent_passing"}, {true, {}});
    if (!row.find("size_mm")) c.fail(e.mark, row.path("size_mm"), "required key is missing");
    if (!row.find("percent_passing")) c.fail(e.mark, row.path("percent_passing"), "required key is missing");
    shear::SieveRow r;
    r.size = row.number("size_mm", 0.0) * kMm.to_si;
    row.check("size_mm", r.size > 0.0, "must be > 0 [mm]");
    const double pp = row.number("percent_passing", 0.0);
    row.check("percent_passing", pp >= 0.0 && pp <= 100.0, "must be in [0, 100] [%]");
    r.passing = pp / 100.0;
    rows.push_back(r);
    rows_out.push_back({{"size_mm", r.size * kMm.from_si}, {"percent_passing", pp}});
  }
  // Ascending order (a table may be written largest first, as sieve tables often are).
  std::vector<std::size_t> idx(rows.size());
  for (std::size_t k = 0; k < idx.size(); ++k) idx[k] = k;
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return rows[a].size < rows[b].size; });
  json sorted_out = json::array();
  for (std::size_t k : idx) {
    cfg.gradation.push_back(rows[k]);
    sorted_out.push_back(rows_out[k]);
  }
  const std::vector<shear::SieveRow>& sorted = cfg.gradation;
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
  out["gradation"] = sorted_out;
}

void parse_snapshots(const MapView& op, ShearConfig& cfg, json& out) {
  const Ctx& c = op.ctx();
  if (const Value* v = op.find("snapshots_mm")) {
    cfg.snapshots.clear();
    if (!v->node.IsNull()) {
      if (!v->node.IsSequence()) c.fail(v->mark, v->path, "expected a list of shear displacements [mm]");
      for (std::size_t k = 0; k < v->node.size(); ++k) {
        const Value e = element(*v, k);
        const double u = as_number(c, e) * kMm.to_si;
        if (!(u >= 0.0 && u <= cfg.shear_displacement + 1e-12))
          c.fail(e.mark, e.path, "must be in [0, shear.displacement_mm]");
        if (!cfg.snapshots.empty() && !(u > cfg.snapshots.back())) c.fail(e.mark, e.path, "must be ascending");
        cfg.snapshots.push_back(u);
      }
    }
  } else {
    cfg.snapshots = {0.0, 0.5 * cfg.shear_displacement, cfg.shear_displacement};
  }
  json snaps = json::array();
  for (double u : cfg.snapshots) snaps.push_back(u * kMm.from_si);
  out["snapshots_mm"] = snaps;
}

void check_specimen_pre(const MapView& sp, const ShearConfig&) {
  if (sp.given("gradation") && sp.find("diameter_mm"))
    sp.ctx().fail(sp.mark("diameter_mm"), sp.path("diameter_mm"), "give either diameter_mm or gradation, not both");
}

void check_specimen_post(const MapView& sp, ShearConfig& cfg) {
  const bool graded = !cfg.gradation.empty();
  sp.check("loose_porosity", cfg.loose_porosity >= 0.62,
           "must be >= 0.62: random placement without overlap jams near a solid fraction of 0.38");
  // Reachable porosity: a random packing of equal spheres is not denser than about 0.36
  // (random close packing); a graded one can be denser.
  const double n_min = graded ? 0.2 : 0.36;
  sp.check("porosity", cfg.porosity >= n_min,
           "cannot be reached: a random packing of " + std::string(graded ? "graded" : "equal") +
               " spheres is not denser than porosity " + (graded ? std::string("0.2") : std::string("0.36")));
  // Particle size against the box: at least 2 particles across each half of the box.
  const double dmax = cfg.max_diameter();
  sp.check(graded ? "gradation" : "diameter_mm", dmax <= cfg.box_height / 4.0 && dmax <= cfg.box_width / 4.0,
           "particle of " + std::to_string(dmax * 1e3) + " mm is larger than the box allows (at most a quarter of " +
               "box.height_mm and of box.width_mm)");
  if (!graded) {
    const double vp = 3.14159265358979323846 / 6.0 * cfg.diameter * cfg.diameter * cfg.diameter;
    const double n = (1.0 - cfg.porosity) * cfg.box_width * cfg.box_width * cfg.box_height / vp;
    sp.check("porosity", std::llround(n) >= 1, "leaves no particle in the box");
  }
}

ShearConfig build(const YAML::Node& root, const Ctx& c, json& out) {
  if (root.IsNull()) c.fail(YAML::Mark(), "", "the run config is empty");
  const std::vector<Section>& all = sections();
  const Section& top_keys = all.front();
  const std::vector<Section> subsections(all.begin() + 1, all.end());
  ShearConfig cfg;
  out = json::object();
  const MapView top(c, {root, root.Mark(), ""}, key_names(top_keys, &subsections), {true, {}});
  for (const Key& k : top_keys.keys) parse_key(top, k, cfg, out);
  for (const Section& s : subsections) {
    const MapView m(c, section(top, s.name), key_names(s), {true, s.retired});
    json& o = out[s.name] = json::object();
    if (s.pre) s.pre(m, cfg);
    for (const Key& k : s.keys) parse_key(m, k, cfg, o);
    if (s.post) s.post(m, cfg);
  }
  // Values that follow from the keys, in the units the engine uses.
  cfg.contact.rolling = true;
  cfg.crushing.growth_stress_limit = cfg.growth_pause_stress_ratio * cfg.axial_stress;
  return cfg;
}

json describe_key(const Section& s, const Key& k) {
  json d;
  d["key"] = *s.name ? std::string(s.name) + "." + k.name : std::string(k.name);
  d["section"] = s.name;
  d["name"] = k.name;
  d["type"] = std::visit(Overload{[](Num) { return "number"; }, [](Int) { return "integer"; },
                                  [](Seed) { return "integer"; }, [](Flag) { return "boolean"; },
                                  [](Text) { return "string"; }, [](const Choice&) { return "choice"; },
                                  [](const Custom& cu) { return cu.columns[0] ? "table" : "list"; }},
                         k.field);
  d["unit"] = k.unit_doc ? k.unit_doc : k.unit.doc;
  if (k.dflt.text) d["default"] = k.dflt.text;
  else if (std::holds_alternative<Flag>(k.field)) d["default"] = k.dflt.value != 0.0 ? "true" : "false";
  else d["default"] = number_text(k.dflt.value);
  d["range"] = range_text(k.range);
  if (const Choice* ch = std::get_if<Choice>(&k.field)) {
    d["choices"] = ch->names;
    std::string names;
    for (const char* n : ch->names) names += (names.empty() ? "" : " or ") + std::string(n);
    d["range"] = names;
  }
  if (const Custom* cu = std::get_if<Custom>(&k.field); cu && cu->columns[0])
    d["columns"] = {cu->columns[0], cu->columns[1]};
  d["source"] = source_tag(k.source);
  d["doc"] = k.doc;
  return d;
}

}  // namespace

json shear_config_keys() {
  json out = json::array();
  for (const Section& s : sections()) {
    json sec;
    sec["section"] = s.name;
    sec["title"] = s.title;
    sec["keys"] = json::array();
    for (const Key& k : s.keys) sec["keys"].push_back(describe_key(s, k));
    for (const Retired& r : s.retired) sec["retired"].push_back({{"name", r.key}, {"hint", r.hint}});
    out.push_back(sec);
  }
  return out;
}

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
    json va = a.contains(key) ? a[key] : json(), vb = b.contains(key) ? b[key] : json();
    if (std::string(key) == "contact") {
      if (va.is_object()) va.erase("stiffness_scale");
      if (vb.is_object()) vb.erase("stiffness_scale");
    }
    const ConfigDifference d = first_difference(va, vb, key);
    if (!d.key.empty()) return d.key;
  }
  return {};
}

}  // namespace crushbox
