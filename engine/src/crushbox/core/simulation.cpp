#include "crushbox/core/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace crushbox {

void Simulation::init() {
  if (!(params.dt > 0.0)) throw std::invalid_argument("time step dt must be > 0");
  if (params.skin <= 0.0) {
    double rmin = 0.0;
    for (std::size_t k = 0; k < particles.size(); ++k)
      rmin = (k == 0) ? particles.r[k] : std::min(rmin, particles.r[k]);
    params.skin = rmin > 0.0 ? 0.2 * rmin : 1e-4;
  }
  for (int a = 0; a < 3; ++a)
    if (domain.periodic[a] && !(domain.hi0[a] > domain.lo0[a]))
      throw std::invalid_argument("periodic axis " + std::to_string(a) + " has an empty box");
  wall_contacts_.set_walls(walls, params.contact);
  initialised_ = true;
  force_rebuild_ = true;
}

double Simulation::stable_time_step(double safety) const {
  double dt = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < particles.size(); ++k) {
    if (particles.fixed[k]) continue;
    dt = std::min(dt, critical_time_step(params.contact, particles.mass_scale[k] * particles.m[k],
                                         particles.r[k]));
  }
  if (!std::isfinite(dt)) throw std::invalid_argument("stable_time_step: no free particle to estimate it from");
  return safety * dt;
}

// ---------------------------------------------------------------- history by id

void Simulation::archive_history() {
  if (archive_.active()) return;  // already archived since the last rebuild (particle change)
  archive_.store(history());      // sorted by (a, b)
}

std::vector<Simulation::HistoryEntry> Simulation::history() const {
  if (archive_.active()) return archive_.entries();  // list is stale; the archive is the truth
  std::vector<HistoryEntry> out;
  pairs_.collect_history(list_, particles.id, out);
  wall_contacts_.collect_history(list_, particles.id, out);
  std::sort(out.begin(), out.end(), entry_less);
  return out;
}

void Simulation::set_history(std::vector<HistoryEntry> entries) {
  archive_.restore(std::move(entries));
  force_rebuild_ = true;
}

bool Simulation::pair_history(ParticleId a, ParticleId b, ContactHistory& out) const {
  const std::int64_t ia = particles.index_of(a), ib = particles.index_of(b);
  if (ia < 0 || ib < 0 || archive_.active() || !list_.built() || list_.patch_pending()) return false;
  const std::uint32_t i = static_cast<std::uint32_t>(std::min(ia, ib)), j = static_cast<std::uint32_t>(std::max(ia, ib));
  bool cross = false;
  std::size_t p = 0;
  if (!list_.find(i, j, cross, p)) return false;
  out = (cross ? pairs_.cross() : pairs_.direct()).history_at(p);
  if (i != ia) { out.shear_force = -out.shear_force; out.rolling_moment = -out.rolling_moment; }
  return true;
}

void Simulation::begin_particle_change() {
  archive_history();
  force_rebuild_ = true;
}

// ---------------------------------------------------------------- neighbour list

bool Simulation::needs_rebuild() const {
  return force_rebuild_ ||
         list_.needs_rebuild(particles, walls, domain.length(time_), params.skin, parallel_);
}

void Simulation::wrap_periodic() {
  if (!domain.any_periodic()) return;
  const Vec3 lo = domain.lo(time_), len = domain.length(time_), rate = domain.length_rate(time_);
  for (std::size_t k = 0; k < particles.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      if (!domain.periodic[a]) continue;
      // An image shifted by −L moves with −dL/dt (LAMMPS `remap v`).
      const double s = std::floor((particles.x[k][a] - lo[a]) / len[a]);
      if (s != 0.0) {
        particles.x[k][a] -= s * len[a];
        if (!particles.fixed[k]) particles.v[k][a] -= s * rate[a];
        if (particles.x[k][a] >= lo[a] + len[a]) particles.x[k][a] = lo[a];  // round-off guard
      }
    }
  }
}

// The history goes to the archive by id first (the search re-sorts the particles), and
// comes back to the new pairs and wall candidates from it.
void Simulation::rebuild() {
  parallel_ = particles.size() >= params.min_parallel_particles;
  archive_history();
  archive_.index();
  wrap_periodic();
  list_.rebuild(particles, walls, domain, domain.lo(time_), domain.length(time_), params.skin,
                params.sort_on_rebuild, parallel_);
  pairs_.reset(list_, particles, params.contact, archive_, parallel_);
  wall_contacts_.reset(list_, particles.id, archive_);
  archive_.clear();
  force_rebuild_ = false;
}

void Simulation::note_fragments(std::size_t k, const Vec3& parent_centre, std::size_t first_new, int count) {
  list_.note_fragments(k, parent_centre, first_new, count);
}

void Simulation::patch() {
  const NeighbourList::Patch changed = list_.patch(particles);
  pairs_.patched(list_, particles, params.contact, changed);
  wall_contacts_.patched(list_, changed);
  parallel_ = particles.size() >= params.min_parallel_particles;
}

// ---------------------------------------------------------------- step

// Per particle, in a fixed order: its cross pairs, its wall candidates; then the stress
// divided by the particle volume; then the wall loads, serially.
void Simulation::gather() {
  const std::size_t n = particles.size();
  const double dt = params.dt;
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f = particles.f[i], t = particles.t[i];
    Sym3 s = particles.stress[i];
    pairs_.add_cross(list_, i, f, t, s);
    // most particles have no wall candidate: no call for them
    if (list_.wall_begin(i) != list_.wall_begin(i + 1)) wall_contacts_.add(i, particles, walls, list_, dt, f, t, s);
    s *= 1.0 / sphere_volume(particles.r[i]);
    particles.f[i] = f;
    particles.t[i] = t;
    particles.stress[i] = s;
  }
  wall_contacts_.sum_loads(walls, list_);
}

void Simulation::step() {
  if (!initialised_) init();
  if (list_.patch_pending() && !force_rebuild_ && !archive_.active()) patch();
  if (needs_rebuild()) rebuild();
  const bool record = params.record_contacts || record_next_;
  pairs_.compute(particles, list_, domain.length(time_), domain.length_rate(time_), params.contact, params.dt,
                 record, parallel_);
  gather();
  recorded_ = record;
  record_next_ = false;
  mark_zone();
  integrator_.step(particles, walls, params.dt, params.gravity, params.local_damping, params.damping_frame,
                   parallel_, zone_, params.zone_damping);
  ++steps_;
  time_ = static_cast<double>(steps_) * params.dt;
}

// Seeds by id, then every particle listed with a seed (pairs within the skin); serial, in
// list order, so the zone does not depend on the thread count.
void Simulation::mark_zone() {
  if (params.zone_seeds.empty() || params.zone_damping == params.local_damping) {
    zone_.clear();
    return;
  }
  const std::size_t n = particles.size();
  zone_.assign(n, 0);
  for (ParticleId id : params.zone_seeds) {
    const std::int64_t k = particles.index_of(id);
    if (k >= 0) zone_[static_cast<std::size_t>(k)] = 2;
  }
  for (const NeighbourList::Pairs* L : {&list_.direct(), &list_.cross()}) {
    for (std::size_t p = 0; p < L->size(); ++p) {
      const std::uint32_t i = L->i[p], j = L->j[p];
      if (zone_[i] == 2 && zone_[j] == 0) zone_[j] = 1;
      if (zone_[j] == 2 && zone_[i] == 0) zone_[i] = 1;
    }
  }
}

// ---------------------------------------------------------------- observables

std::vector<ContactRecord> Simulation::contacts() const {
  std::vector<ContactRecord> out;
  const std::size_t n = std::min(particles.size(), list_.wall_slots());
  if (archive_.active()) return out;  // particle set changed since the last force pass
  if (!recorded_ && list_.direct().size() + list_.cross().size() > 0)
    throw std::logic_error("contacts(): the last step kept no contact records (record_next_step())");
  for (int l = 0; l < 2; ++l) {
    const NeighbourList::Pairs& L = l == 0 ? list_.direct() : list_.cross();
    const PairForces::PairState& S = l == 0 ? pairs_.direct() : pairs_.cross();
    for (std::size_t p = 0; p < L.size(); ++p) {
      if (!S.touch[p]) continue;
      ContactRecord c;
      c.id_i = particles.id[L.i[p]];
      c.id_j = particles.id[L.j[p]];
      c.normal = Vec3(S.nx[p], S.ny[p], S.nz[p]);
      c.point = Vec3(S.cx[p], S.cy[p], S.cz[p]);
      const Vec3 fp(S.fx[p], S.fy[p], S.fz[p]);
      c.fn = -fp.dot(c.normal);
      c.ft = fp + c.fn * c.normal;
      c.moment = Vec3(S.mx[p], S.my[p], S.mz[p]);
      c.overlap = 2.0 * S.half[p];
      out.push_back(c);
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t q = list_.wall_begin(i); q < list_.wall_begin(i + 1); ++q) {
      if (!wall_contacts_.touching(q)) continue;
      const WallContacts::Result& r = wall_contacts_.result(q);
      ContactRecord c;
      c.id_i = particles.id[i];
      c.wall = list_.wall_index()[q];
      c.normal = r.normal;
      c.point = r.point;
      c.fn = -r.force.dot(c.normal);
      c.ft = r.force + c.fn * c.normal;
      c.moment = r.moment;
      c.overlap = 2.0 * (particles.r[i] - r.a);
      out.push_back(c);
    }
  // Canonical order, independent of the engine's particle order: pairs oriented so that
  // id_i < id_j (vectors as acting on id_i) and sorted by (id_i, id_j), then wall contacts
  // sorted by (id_i, wall).
  for (ContactRecord& c : out)
    if (c.wall < 0 && c.id_i > c.id_j) {
      std::swap(c.id_i, c.id_j);
      c.normal = -c.normal;
      c.ft = -c.ft;
      c.moment = -c.moment;
    }
  std::sort(out.begin(), out.end(), [](const ContactRecord& a, const ContactRecord& b) {
    const bool wa = a.wall >= 0, wb = b.wall >= 0;
    if (wa != wb) return wb;
    if (a.id_i != b.id_i) return a.id_i < b.id_i;
    return wa ? a.wall < b.wall : a.id_j < b.id_j;
  });
  return out;
}

std::vector<std::uint16_t> Simulation::coordination() const {
  const std::size_t n = particles.size();
  std::vector<std::uint16_t> z(n, 0);
  if (archive_.active() || list_.wall_slots() != n) return z;
  for (int l = 0; l < 2; ++l) {
    const NeighbourList::Pairs& L = l == 0 ? list_.direct() : list_.cross();
    const PairForces::PairState& S = l == 0 ? pairs_.direct() : pairs_.cross();
    for (std::size_t p = 0; p < L.size(); ++p)
      if (S.touch[p]) { ++z[L.i[p]]; ++z[L.j[p]]; }
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t c = list_.wall_begin(i); c < list_.wall_begin(i + 1); ++c) z[i] += wall_contacts_.touching(c);
  return z;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    e += sphere_kinetic_energy(particles.m[k], particles.r[k], particles.v[k], particles.w[k]);
  }
  return e;
}

}  // namespace crushbox
