#include "crushbox/shear/apparatus.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace crushbox::shear {

namespace {
constexpr double kPi = 3.14159265358979323846;
double sphere_vol_d(double d) { return kPi / 6.0 * d * d * d; }
}  // namespace

const char* wall_name(int w) {
  static const char* names[kWallCount] = {"bottom",  "lower_xm", "lower_xp", "upper_xm",   "upper_xp",
                                          "front_ym", "back_yp", "platen",   "flap_upper", "flap_lower"};
  return (w >= 0 && w < kWallCount) ? names[w] : "?";
}

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::compress: return "compress";
    case Stage::consolidate: return "consolidate";
    case Stage::consolidated: return "consolidated";
    case Stage::shear: return "shear";
    case Stage::done: return "done";
  }
  return "?";
}

double inertial_number(double shear_velocity, double height, double diameter, double density, double stress) {
  return shear_velocity / height * diameter * std::sqrt(density / stress);
}

Apparatus::Apparatus(const ShearConfig& c) : cfg(c), rng(c.seed) { fragmentation.params = c.crushing; }

double Apparatus::total_mass() const {
  double m = 0.0;
  for (double x : sim.particles.m) m += x;
  return m;
}

double Apparatus::solid_volume() const {
  double v = 0.0;
  for (double r : sim.particles.r) v += sphere_volume(r);
  return v;
}

double Apparatus::mean_diameter() const {
  const auto& r = sim.particles.r;
  if (r.empty()) return cfg.diameter;
  double s = 0.0;
  for (double x : r) s += 2.0 * x;
  return s / static_cast<double>(r.size());
}

double Apparatus::displacement() const { return sim.walls[kUpperXm].centre.x() + 0.5 * cfg.box_width; }

// Sizes: monodisperse N = round((1 − n)·V_box/V_p); with a sieve table, each interval
// gets its share of the solid volume (1 − n)·V_box, filled with sizes drawn from a
// Gaussian centred in the interval and truncated to it ("Gaussian distribution between
// partitions"), until the next particle would overshoot the share by more than half its volume.
std::vector<double> Apparatus::draw_diameters() {
  const double vbox = cfg.box_width * cfg.box_width * cfg.box_height;
  const double vs = (1.0 - cfg.porosity) * vbox;
  std::vector<double> d;
  if (cfg.gradation.empty()) {
    const auto n = static_cast<std::size_t>(std::llround(vs / sphere_vol_d(cfg.diameter)));
    d.assign(n, cfg.diameter);
    return d;
  }
  const auto& g = cfg.gradation;
  for (std::size_t k = 1; k < g.size(); ++k) {
    const double lo = g[k - 1].size, hi = g[k].size, share = (g[k].passing - g[k - 1].passing) * vs;
    if (share <= 0.0) continue;
    std::normal_distribution<double> gauss(0.5 * (lo + hi), cfg.gaussian_sigma_fraction * (hi - lo));
    double acc = 0.0;
    for (;;) {
      double x;
      do x = gauss(rng); while (!(x >= lo && x <= hi));
      const double v = sphere_vol_d(x);
      if (acc + 0.5 * v > share) break;
      acc += v;
      d.push_back(x);
    }
  }
  std::sort(d.begin(), d.end(), std::greater<double>());  // largest placed first
  return d;
}

void Apparatus::build_walls(double loose_height) {
  const double W = cfg.box_width, H = cfg.box_height, L = cfg.flap_length;
  loose_height_ = loose_height;
  top_ = loose_height + cfg.max_diameter();
  sim.walls.clear();
  auto add = [&](int idx, const Vec3& c, const Vec3& n, const Vec3& u, double hu, double hv) {
    Wall w = make_wall(wall_name(idx), c, n, u, hu, hv);
    w.friction = cfg.wall_friction;
    w.rolling_friction = cfg.wall_rolling_friction;
    sim.walls.push_back(w);
  };
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  add(kBottom, Vec3(0, 0, 0), Z, X, W / 2, W / 2);
  add(kLowerXm, Vec3(-W / 2, 0, H / 4), X, Y, W / 2, H / 4);
  add(kLowerXp, Vec3(W / 2, 0, H / 4), -X, Y, W / 2, H / 4);
  const double zu = 0.5 * (H / 2 + top_), hu = 0.5 * (top_ - H / 2);
  add(kUpperXm, Vec3(-W / 2, 0, zu), X, Y, W / 2, hu);
  add(kUpperXp, Vec3(W / 2, 0, zu), -X, Y, W / 2, hu);
  add(kYm, Vec3(0, -W / 2, top_ / 2), Y, X, W / 2 + L, top_ / 2);
  add(kYp, Vec3(0, W / 2, top_ / 2), -Y, X, W / 2 + L, top_ / 2);
  add(kPlaten, Vec3(0, 0, loose_height), -Z, X, W / 2, W / 2);
  add(kFlapUpper, Vec3(-W / 2 - L / 2, 0, H / 2), Z, X, L / 2, W / 2);
  add(kFlapLower, Vec3(W / 2 + L / 2, 0, H / 2), Z, X, L / 2, W / 2);
}

void Apparatus::set_params(double dt, double skin) {
  sim.params.contact = contact_params();
  sim.params.gravity = Vec3(0, 0, -cfg.gravity);
  sim.params.dt = dt;
  sim.params.skin = skin;
  sim.params.record_contacts = false;
  apply_stage_params();
}

void Apparatus::soften_prepared_contacts(double prepared) {
  const double ratio = cfg.stiffness_scale / prepared;
  if (!(ratio <= 1.0)) {
    std::ostringstream m;
    m << "contact.stiffness_scale: " << cfg.stiffness_scale << " is stiffer than the " << prepared
      << " the specimen was prepared at (a shear may only soften its specimen)";
    throw std::invalid_argument(m.str());
  }
  prepared_stiffness_scale = prepared;
  if (ratio == 1.0) return;
  std::vector<Simulation::HistoryEntry> h = sim.history();
  for (auto& e : h) {
    e.h.shear_force = e.h.shear_force * ratio;
    e.h.rolling_moment = e.h.rolling_moment * ratio;
  }
  sim.set_history(std::move(h));
  set_params(sim.params.dt / std::sqrt(ratio), sim.params.skin);
}

void Apparatus::apply_stage_params() {
  sim.params.contact.mu = stage == Stage::compress ? cfg.compress_friction : cfg.contact.mu;
  sim.params.contact.mu_roll = stage == Stage::compress ? cfg.compress_rolling_friction : cfg.contact.mu_roll;
  const bool shearing = stage == Stage::shear || stage == Stage::done;
  sim.params.local_damping = shearing ? cfg.shear_local_damping : cfg.local_damping;
  sim.params.zone_damping = shearing ? cfg.shear_crush_damping : sim.params.local_damping;
  sim.params.contact.beta_n = sim.params.contact.beta_s = shearing ? cfg.shear_contact_damping : 0.0;
  DampingFrame& fr = sim.params.damping_frame;
  fr = DampingFrame{};
  if (shearing && cfg.shear_damping_frame == ShearDampingFrame::box_halves) {
    fr.kind = DampingFrame::Kind::box_halves;
    fr.z_split = 0.5 * cfg.box_height;  // the gap between the halves
    fr.v_above = Vec3(cfg.shear_velocity, 0, 0);
  } else if (shearing && cfg.shear_damping_frame == ShearDampingFrame::layers) {
    fr.kind = DampingFrame::Kind::layers;
    fr.dz = cfg.shear_damping_layer;
    fr.measure_layers(sim.particles);
  }
  sim.init();
}

void Apparatus::generate_specimen() {
  const std::vector<double> d = draw_diameters();
  if (d.empty()) throw std::runtime_error("specimen: no particle fits the requested solid volume");
  const double W = cfg.box_width;
  double vs = 0.0;
  for (double x : d) vs += sphere_vol_d(x);
  const double hl = vs / ((1.0 - cfg.loose_porosity) * W * W);
  // Random sequential placement without overlap, in the box plan and [0, hl].
  const double cell = d.front();
  const int nx = std::max(1, static_cast<int>(W / cell)), nz = std::max(1, static_cast<int>(hl / cell));
  const double cx = W / nx, cz = hl / nz;
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nx) * nx * nz);
  std::vector<Vec3> pos;
  std::vector<double> rad;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto cell_of = [&](const Vec3& p, int c[3]) {
    c[0] = std::clamp(static_cast<int>((p.x() + W / 2) / cx), 0, nx - 1);
    c[1] = std::clamp(static_cast<int>((p.y() + W / 2) / cx), 0, nx - 1);
    c[2] = std::clamp(static_cast<int>(p.z() / cz), 0, nz - 1);
  };
  for (std::size_t k = 0; k < d.size(); ++k) {
    const double r = 0.5 * d[k];
    bool placed = false;
    for (std::int64_t a = 0; a < cfg.placement_attempts && !placed; ++a) {
      const Vec3 p(-W / 2 + r + (W - 2 * r) * unit(rng), -W / 2 + r + (W - 2 * r) * unit(rng),
                   r + (hl - 2 * r) * unit(rng));
      int c[3];
      cell_of(p, c);
      bool ok = true;
      for (int dz = -1; dz <= 1 && ok; ++dz)
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            const int ix = c[0] + dx, iy = c[1] + dy, iz = c[2] + dz;
            if (ix < 0 || iy < 0 || iz < 0 || ix >= nx || iy >= nx || iz >= nz) continue;
            for (std::uint32_t q : grid[(static_cast<std::size_t>(iz) * nx + iy) * nx + ix]) {
              const double s = r + rad[q];
              if ((pos[q] - p).squaredNorm() < s * s) { ok = false; break; }
            }
          }
      if (!ok) continue;
      grid[(static_cast<std::size_t>(c[2]) * nx + c[1]) * nx + c[0]].push_back(static_cast<std::uint32_t>(pos.size()));
      pos.push_back(p);
      rad.push_back(r);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("specimen: could not place particle " + std::to_string(k + 1) + " of " +
                               std::to_string(d.size()) + " without overlap in " +
                               std::to_string(cfg.placement_attempts) +
                               " attempts (specimen.loose_porosity too low for this gradation?)");
  }
  build_walls(hl);
  sim.particles = Particles{};
  for (std::size_t k = 0; k < pos.size(); ++k) {
    ParticleInit pi;
    pi.position = pos[k];
    pi.radius = rad[k];
    pi.density = cfg.density;
    sim.particles.add(pi);
  }
  double rmin = rad.front();
  for (double r : rad) rmin = std::min(rmin, r);
  sim.params.contact = contact_params();
  const double dt = sim.stable_time_step(cfg.dt_safety);
  stage = Stage::compress;
  set_params(dt, 0.2 * rmin);

  // Generated vs target distribution (by mass) at the sieve sizes.
  gradation = {};
  if (!cfg.gradation.empty()) {
    for (const SieveRow& s : cfg.gradation) {
      double below = 0.0;
      for (double x : d) if (x <= s.size) below += sphere_vol_d(x);
      gradation.size.push_back(s.size);
      gradation.target_passing.push_back(s.passing);
      gradation.generated_passing.push_back(below / vs);
    }
  }
  stage = Stage::compress;
  stage_start_step = 0;
}

ContactParams Apparatus::contact_params() const {
  ContactParams p = cfg.contact;
  p.kn *= cfg.stiffness_scale;
  p.ks *= cfg.stiffness_scale;
  return p;
}

// The ramp is a smoothstep S(x) = 3x² − 2x³ in time, sampled at mid-steps, over N steps:
// the acceleration starts and ends at 0, and the displacement during it is N·v·dt/2 (the
// samples are symmetric about x = 1/2), so N = 2·ramp/(v·dt).
std::int64_t Apparatus::shear_ramp_steps() const {
  return std::llround(2.0 * cfg.shear_ramp / (cfg.shear_velocity * sim.params.dt));
}
double Apparatus::shear_velocity_at(std::int64_t j) const {
  const std::int64_t n = shear_ramp_steps();
  if (j > n) return cfg.shear_velocity;
  const double x = (static_cast<double>(j) - 0.5) / static_cast<double>(n);
  return cfg.shear_velocity * x * x * (3.0 - 2.0 * x);
}
double Apparatus::shear_displacement_after(std::int64_t j) const {
  const std::int64_t n = shear_ramp_steps();
  const double step = cfg.shear_velocity * sim.params.dt;
  if (j >= n) return step * (0.5 * static_cast<double>(n) + static_cast<double>(j - n));
  // Σ_{i≤j} S((i − ½)/n) in closed form: Σ(i − ½)² = j(4j² − 1)/12, Σ(i − ½)³ = j²(2j² − 1)/8.
  const double J = static_cast<double>(j), N = static_cast<double>(n);
  return step * (J * (4.0 * J * J - 1.0) / (4.0 * N * N) - J * J * (2.0 * J * J - 1.0) / (4.0 * N * N * N));
}
std::int64_t Apparatus::shear_step_at(double u) const {
  const std::int64_t n = shear_ramp_steps();
  const double step = cfg.shear_velocity * sim.params.dt;
  if (u >= shear_displacement_after(n)) return n + std::llround((u - shear_displacement_after(n)) / step);
  std::int64_t lo = 0, hi = n;  // u(lo) < u <= u(hi)
  while (hi - lo > 1) {
    const std::int64_t mid = lo + (hi - lo) / 2;
    (shear_displacement_after(mid) < u ? lo : hi) = mid;
  }
  return u - shear_displacement_after(lo) < shear_displacement_after(hi) - u ? lo : hi;
}
std::int64_t Apparatus::shear_steps_total() const {
  return std::max<std::int64_t>(1, shear_step_at(cfg.shear_displacement));
}
std::vector<std::int64_t> Apparatus::shear_series_steps() const {
  std::vector<std::int64_t> s;
  const std::int64_t total = shear_steps_total();
  for (std::int64_t k = 1;; ++k) {
    const std::int64_t j = shear_step_at(static_cast<double>(k) * cfg.series_every);
    if (j >= total) break;
    if (j > 1 && (s.empty() || j > s.back())) s.push_back(j);
  }
  return s;
}
std::vector<std::int64_t> Apparatus::snapshot_steps() const {
  std::vector<std::int64_t> s;
  for (double u : cfg.snapshots) s.push_back(std::clamp<std::int64_t>(shear_step_at(u), 1, shear_steps_total()));
  return s;
}

void Apparatus::advance(bool record) {
  Wall& platen = sim.walls[kPlaten];
  const double A = area(), sigma = platen.force.z() / A, target = cfg.axial_stress;
  auto servo_velocity = [&]() {
    const double gain = cfg.servo_alpha / (sim.params.contact.kn * static_cast<double>(platen_contacts) *
                                           sim.params.dt);
    // PI: the proportional part G·ΔF, plus an integral part that carries the steady
    // velocity (dilation, contraction) so that no steady stress error is needed for it.
    const double vp = gain * (sigma - target) * A;
    servo_integral_velocity = std::clamp(servo_integral_velocity + cfg.servo_integral * vp, -cfg.servo_max_velocity,
                                         cfg.servo_max_velocity);
    return std::clamp(vp + servo_integral_velocity, -cfg.servo_max_velocity, cfg.servo_max_velocity);
  };
  switch (stage) {
    case Stage::compress: {
      const double f = std::clamp((height() - cfg.box_height) / cfg.compress_ramp, cfg.compress_min_fraction, 1.0);
      platen.velocity = Vec3(0, 0, -cfg.compress_velocity * f);
      break;
    }
    case Stage::consolidate:
      platen.velocity = Vec3(0, 0, servo_velocity());
      break;
    case Stage::shear: {
      const double v = shear_velocity_at(sim.step_count() + 1 - shear_start_step);
      for (int w : {kUpperXm, kUpperXp, kFlapUpper}) sim.walls[w].velocity = Vec3(v, 0, 0);
      platen.velocity = Vec3(v, 0, servo_velocity());
      DampingFrame& fr = sim.params.damping_frame;
      if (fr.kind == DampingFrame::Kind::box_halves) fr.v_above = Vec3(v, 0, 0);
      if (fr.kind == DampingFrame::Kind::layers) fr.measure_layers(sim.particles);
      break;
    }
    default:
      for (Wall& w : sim.walls) w.velocity.setZero();
      break;
  }
  const bool crushing = stage == Stage::shear && !cfg.unbreakable;
  if (crushing && fragmentation.crush_and_grow(sim, displacement()) > 0) {
    const auto n = fragmentation.counts_by_generation();
    std::copy(n.begin(), n.end(), crush);
  }
  if (crushing) {  // the damping zone follows the growing children
    sim.params.zone_seeds.clear();
    for (const GrowingChild& c : fragmentation.growing) sim.params.zone_seeds.push_back(c.id);
  }
  if (record) sim.record_next_step();
  sim.step();
  if (platen.contacts > 0) platen_contacts = platen.contacts;
  if (stage == Stage::shear) stress_history.update(sim.particles);
  if (crushing && record) fragmentation.sample_overlaps(sim);
  if (stage == Stage::shear) {  // work of the walls on the particles: −F_wall·v_wall·dt
    for (const Wall& w : sim.walls) wall_work -= w.force.dot(w.velocity) * sim.params.dt;
    damping_work += sim.last_damping_work();
  }
  const double s_now = platen.force.z() / A;
  if (stage == Stage::compress) {
    const bool at_height = height() <= cfg.box_height;
    const bool jammed = height() - cfg.box_height < cfg.compress_ramp && s_now > cfg.compress_jam_stress_factor * target;
    if (at_height || jammed) {
      compression_end_height = height();
      begin_consolidation();
    }
  }
  if (stage == Stage::shear) {
    const double dev = (s_now - target) / target;
    servo.sum_dev += dev;
    servo.sum_abs += std::abs(dev);
    servo.max_abs = std::max(servo.max_abs, std::abs(dev));
    ++servo.count;
  }
}

void Apparatus::count_contacts(std::int64_t& pairs, std::int64_t& platen) const {
  pairs = platen = 0;
  for (const ContactRecord& c : sim.contacts()) {
    if (c.wall < 0) ++pairs;
    else if (c.wall == kPlaten) ++platen;
  }
}

double Apparatus::unbalanced_force_ratio() const {
  const auto& P = sim.particles;
  const Vec3 g = sim.params.gravity;
  double fu = 0.0;
  std::int64_t np = 0;
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (P.fixed[k]) continue;
    fu += (P.f[k] + P.m[k] * g).norm();
    ++np;
  }
  double fc = 0.0;
  std::int64_t nc = 0;
  for (const ContactRecord& c : sim.contacts()) {
    fc += std::sqrt(c.fn * c.fn + c.ft.squaredNorm());
    ++nc;
  }
  if (np == 0) return 0.0;
  if (nc == 0 || fc == 0.0) return std::numeric_limits<double>::infinity();
  return (fu / static_cast<double>(np)) / (fc / static_cast<double>(nc));
}

std::int64_t Apparatus::count_outside() const {
  const double W = cfg.box_width, H = cfg.box_height, u = displacement(), h = height();
  std::int64_t out = 0;
  for (const Vec3& p : sim.particles.x) {
    const bool y_ok = std::abs(p.y()) <= W / 2;
    const bool lower = p.z() >= 0.0 && p.z() <= H / 2 && std::abs(p.x()) <= W / 2;
    const bool upper = p.z() >= H / 2 && p.z() <= h && p.x() >= -W / 2 + u && p.x() <= W / 2 + u;
    if (!(y_ok && (lower || upper))) ++out;
  }
  return out;
}

SeriesRow Apparatus::measure(bool need) {
  SeriesRow row;
  const double W = cfg.box_width, A = area();
  row.step = sim.step_count();
  row.time = sim.time();
  row.stage = static_cast<std::int32_t>(stage);
  row.shear_displacement = displacement();
  double fx = 0.0;
  for (int w : {kUpperXm, kUpperXp, kFlapUpper}) fx += sim.walls[w].force.x();
  row.shear_stress_nominal = -fx / A;
  row.shear_stress_corrected = -fx / (W * (W - row.shear_displacement));
  double fx_lower = 0.0;
  for (int w : {kLowerXm, kLowerXp, kFlapLower}) fx_lower += sim.walls[w].force.x();
  row.shear_stress_lower_box = fx_lower / A;
  row.axial_stress = sim.walls[kPlaten].force.z() / A;
  row.height = height();
  row.height_change = stage == Stage::shear || stage == Stage::done ? row.height - shear_start_height : 0.0;
  row.porosity = 1.0 - solid_volume() / (A * row.height);
  row.particle_count = static_cast<std::int64_t>(sim.particles.size());
  row.kinetic_energy = sim.kinetic_energy();
  if (need) {
    std::int64_t pairs = 0, pc = 0;
    count_contacts(pairs, pc);
    row.platen_contacts = pc;
    const double n = static_cast<double>(row.particle_count);
    row.coordination = row.particle_count ? 2.0 * static_cast<double>(pairs) / n : 0.0;
    row.unbalanced_force_ratio = unbalanced_force_ratio();
  }
  if (stage == Stage::shear)
    row.inertial_number = inertial_number(cfg.shear_velocity, row.height, mean_diameter(), cfg.density, cfg.axial_stress);
  row.outside = count_outside();
  for (int g = 0; g < 4; ++g) row.crush_events[g] = crush[g];
  row.wall_work = wall_work;
  row.damping_work = damping_work;
  return row;
}

Balances Apparatus::balances() const {
  Balances b;
  const Fragmentation& fr = fragmentation;
  b.events = static_cast<std::int64_t>(fr.events.size());
  b.growing_children = static_cast<std::int64_t>(fr.growing.size());
  b.mass_initial = shear_start_mass;
  b.mass_final = total_mass();
  b.volume_initial = shear_start_volume;
  b.volume_final = solid_volume();
  b.missing_volume = fr.missing_volume(sim.particles);
  b.wall_work = wall_work;
  b.damping_work = damping_work;
  for (const CrushEvent& e : fr.events) {
    b.growth_work_total += e.growth_work;
    b.kinetic_energy_injected_total += e.ke_injected;
    b.kinetic_energy_injected_max = std::max(b.kinetic_energy_injected_max, e.ke_injected);
    b.max_overlap_ratio = std::max(b.max_overlap_ratio, e.max_overlap_ratio);
    b.kinetic_energy_change_at_birth_total += e.ke_birth - e.ke_parent;
  }
  // The smallest particle (the first of the smallest, in storage order) and its inertial-mass scale.
  const Particles& P = sim.particles;
  double dmin = 0.0, smin = 1.0;
  for (std::size_t k = 0; k < P.size(); ++k)
    if (dmin == 0.0 || 2.0 * P.r[k] < dmin) { dmin = 2.0 * P.r[k]; smin = P.mass_scale[k]; }
  b.smallest_diameter = dmin;
  b.smallest_inertial_number = inertial_number(cfg.shear_velocity, height(), dmin, cfg.density * smin, cfg.axial_stress);
  return b;
}

Snapshot Apparatus::snapshot(double target) const {
  Snapshot s = particle_snapshot();
  s.target = target;
  s.contacts = sim.contacts();  // canonical order (ids)
  return s;
}

Snapshot Apparatus::particle_snapshot() const {
  Snapshot s;
  s.target = -1.0;
  s.step = sim.step_count();
  s.displacement = displacement();
  const auto& P = sim.particles;
  std::vector<std::size_t> order(P.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return P.id[a] < P.id[b]; });
  for (std::size_t k : order) {
    s.id.push_back(P.id[k]);
    s.x.push_back(P.x[k]);
    s.r.push_back(P.r[k]);
    s.generation.push_back(P.generation[k]);
    s.parent.push_back(P.parent[k]);
  }
  return s;
}

void Apparatus::begin_consolidation() {
  stage = Stage::consolidate;
  servo_integral_velocity = 0.0;
  apply_stage_params();  // the specimen's own friction from here on
  stage_start_step = sim.step_count();
  sim.walls[kPlaten].velocity.setZero();
}

void Apparatus::finish_consolidation(const SeriesRow& last) {
  consolidation.steps = sim.step_count();
  consolidation.time = sim.time();
  consolidation.porosity = last.porosity;
  consolidation.coordination = last.coordination;
  consolidation.ufr = last.unbalanced_force_ratio;
  consolidation.sigma_axial = last.axial_stress;
  consolidation.height = last.height;
  consolidation.particles = last.particle_count;
  stage = Stage::consolidated;
  stage_start_step = sim.step_count();
  for (Wall& w : sim.walls) w.velocity.setZero();
}

void Apparatus::begin_shear() {
  stage = Stage::shear;
  stage_start_step = sim.step_count();
  shear_start_step = sim.step_count();
  shear_start_height = height();
  servo = {};
  wall_work = 0.0;
  damping_work = 0.0;
  shear_start_mass = total_mass();
  shear_start_volume = solid_volume();
  apply_stage_params();  // the shear stage's damping
  // the stresses at hand (the consolidated specimen's) are the history's first
  stress_history.begin(sim.particles, sim.step_count());
  stress_history.update(sim.particles);
  if (cfg.unbreakable) return;
  fragmentation = Fragmentation{};
  fragmentation.params = cfg.crushing;
  fragmentation.init(sim.particles);
  if (!cfg.crushing.inertial_mass_scaling) {
    // Without inertial-mass scaling the smallest possible fragment sets the time step:
    // dt ∝ √(m/k) ∝ d^1.5 at constant stiffness. Smallest fragment: the child of the
    // smallest generation still larger than d_lim.
    const double d0 = 2.0 * *std::min_element(sim.particles.r.begin(), sim.particles.r.end());
    int g = 0;
    while (generation_diameter(d0, g) > cfg.crushing.d_lim && g < 16) ++g;
    const double ratio = generation_diameter(d0, g) / d0;
    const double shrink = ratio * std::sqrt(ratio);
    sim.params.dt *= shrink;
  }
  // From the final dt: the growth lasts cfg.growth_time whatever the time step.
  fragmentation.params.growth_steps = growth_steps_for(cfg.growth_time, sim.params.dt);
}

std::int64_t growth_steps_for(double duration, double dt) {
  return std::max<std::int64_t>(1, std::llround(duration / dt));
}

std::string Apparatus::instability() const {
  const auto& P = sim.particles;
  const double v2 = cfg.instability_speed * cfg.instability_speed;
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (!P.x[k].allFinite() || !P.v[k].allFinite() || !P.w[k].allFinite() || !P.f[k].allFinite())
      return "particle " + std::to_string(P.id[k]) + " has a non-finite position, velocity or force";
    if (P.v[k].squaredNorm() > v2)
      return "particle " + std::to_string(P.id[k]) + " moves at " + std::to_string(P.v[k].norm()) +
             " m/s, above run.instability_speed_m_s (kinetic energy " + std::to_string(sim.kinetic_energy()) + " J)";
  }
  for (const Wall& w : sim.walls)
    if (!w.force.allFinite() || !w.centre.allFinite()) return "wall " + w.name + " has a non-finite force or position";
  const std::int64_t out = count_outside();
  if (out > 0) return std::to_string(out) + " particle(s) outside every wall of the box";
  return {};
}

}  // namespace crushbox::shear
