#include "crushbox/core/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace crushbox {

namespace {

constexpr int kMaxCellsPerAxis = 1 << 10;

// Archive ordering: by (a, b).
bool entry_less(const Simulation::HistoryEntry& x, const Simulation::HistoryEntry& y) {
  return x.a < y.a || (x.a == y.a && x.b < y.b);
}

bool is_zero(const ContactHistory& h) {
  return h.shear_force.squaredNorm() == 0.0 && h.rolling_moment.squaredNorm() == 0.0;
}

// Looks up (a, b) in a sorted archive; null if absent.
const Simulation::HistoryEntry* find_entry(const std::vector<Simulation::HistoryEntry>& archive,
                                           ParticleId a, ParticleId b) {
  Simulation::HistoryEntry key{a, b, {}};
  auto it = std::lower_bound(archive.begin(), archive.end(), key, entry_less);
  if (it != archive.end() && it->a == a && it->b == b) return &*it;
  return nullptr;
}

inline int sign_component(double x) { return (x > 0.0) - (x < 0.0); }

}  // namespace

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
  wall_params_.clear();
  for (const Wall& w : walls) {
    ContactParams p = params.contact;
    p.mu = w.friction;
    p.mu_roll = w.rolling_friction;
    p.rolling = params.contact.rolling && w.rolling_friction > 0.0;
    wall_params_.push_back(p);
  }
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
  return safety * dt;
}

// ---------------------------------------------------------------- history by id

void Simulation::archive_history() {
  if (archived_) return;  // already archived since the last rebuild (particle change)
  archive_ = history();
  std::sort(archive_.begin(), archive_.end(), entry_less);
  archived_ = true;
}

std::vector<Simulation::HistoryEntry> Simulation::history() const {
  std::vector<HistoryEntry> out;
  if (archived_) return archive_;  // list is stale; the archive is the truth
  const auto& id = particles.id;
  const std::size_t n = std::min(particles.size(), pair_off_.empty() ? 0 : pair_off_.size() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      const ContactHistory& h = pair_hist_[p];
      if (is_zero(h)) continue;
      const ParticleId a = id[i], b = id[pair_j_[p]];
      if (a < b) out.push_back({a, b, h});
      else out.push_back({b, a, {-h.shear_force, -h.rolling_moment}});
    }
    for (std::uint32_t c = wc_off_[i]; c < wc_off_[i + 1]; ++c)
      if (!is_zero(wc_hist_[c])) out.push_back({id[i], -1 - ParticleId(wc_wall_[c]), wc_hist_[c]});
  }
  std::sort(out.begin(), out.end(), entry_less);
  return out;
}

void Simulation::set_history(std::vector<HistoryEntry> entries) {
  for (auto& e : entries) {
    if (e.b >= 0 && e.a > e.b) {
      std::swap(e.a, e.b);
      e.h.shear_force = -e.h.shear_force;
      e.h.rolling_moment = -e.h.rolling_moment;
    }
  }
  std::sort(entries.begin(), entries.end(), entry_less);
  archive_ = std::move(entries);
  archived_ = true;
  force_rebuild_ = true;
}

bool Simulation::pair_history(ParticleId a, ParticleId b, ContactHistory& out) const {
  const std::int64_t ia = particles.index_of(a), ib = particles.index_of(b);
  if (ia < 0 || ib < 0 || archived_ || pair_off_.empty()) return false;
  const std::int64_t i = std::min(ia, ib), j = std::max(ia, ib);
  for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
    if (pair_j_[p] != j) continue;
    out = pair_hist_[p];
    if (i != ia) { out.shear_force = -out.shear_force; out.rolling_moment = -out.rolling_moment; }
    return true;
  }
  return false;
}

void Simulation::begin_particle_change() {
  archive_history();
  force_rebuild_ = true;
}

// ---------------------------------------------------------------- neighbour list

bool Simulation::needs_rebuild() const {
  if (force_rebuild_ || x_build_.size() != particles.size()) return true;
  double max_p2 = 0.0;
  const std::size_t n = particles.size();
  const Vec3* x = particles.x.data();
  const Vec3* xb = x_build_.data();
#pragma omp parallel for schedule(static) reduction(max : max_p2)
  for (std::size_t k = 0; k < n; ++k) max_p2 = std::max(max_p2, (x[k] - xb[k]).squaredNorm());
  const double max_p = std::sqrt(max_p2);
  double max_w = 0.0;
  for (std::size_t k = 0; k < walls.size(); ++k)
    max_w = std::max(max_w, (walls[k].centre - wall_build_[k]).norm());
  // Pairs: each side moved at most max_p, and a periodic image at most by the change in
  // box length. Walls: particle and wall together within the full skin.
  const double box_change = (domain.length(time_) - box_build_).cwiseAbs().maxCoeff();
  return 2.0 * max_p + box_change > params.skin || max_p + max_w > params.skin;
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

void Simulation::sort_by_cell() {
  const std::size_t n = particles.size();
  // grid_ has been laid out already; counting sort by cell (stable: keeps index order)
  const std::size_t ncell = grid_.cell_start.size() - 1;
  std::vector<std::uint32_t> cell(n), count(ncell + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    int c[3];
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int>(std::floor((particles.x[k][a] - grid_.origin[a]) / grid_.size[a]));
      c[a] = std::clamp(c[a], 0, grid_.n[a] - 1);
    }
    cell[k] = static_cast<std::uint32_t>((c[2] * grid_.n[1] + c[1]) * grid_.n[0] + c[0]);
    ++count[cell[k] + 1];
  }
  for (std::size_t c = 0; c < ncell; ++c) count[c + 1] += count[c];
  grid_.cell_start = count;
  grid_.cell_particles.assign(n, 0);
  std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
  for (std::size_t k = 0; k < n; ++k) grid_.cell_particles[fill[cell[k]]++] = static_cast<std::uint32_t>(k);
  if (params.sort_on_rebuild) {
    particles.permute(grid_.cell_particles);
    for (std::size_t k = 0; k < n; ++k) grid_.cell_particles[k] = static_cast<std::uint32_t>(k);
  }
}

void Simulation::build_pairs() {
  const std::size_t n = particles.size();
  const Vec3 len = domain.length(time_);
  double rmax = 0.0;
  for (double r : particles.r) rmax = std::max(rmax, r);
  const double cut_cell = 2.0 * rmax + params.skin;

  // Grid layout: periodic axes span the box; open axes span the particles' bounding box.
  Vec3 bmin = Vec3::Constant(0.0), bmax = Vec3::Constant(0.0);
  if (n > 0) {
    bmin = bmax = particles.x[0];
    for (const Vec3& p : particles.x) { bmin = bmin.cwiseMin(p); bmax = bmax.cwiseMax(p); }
  }
  const Vec3 lo = domain.lo(time_);
  for (int a = 0; a < 3; ++a) {
    if (domain.periodic[a]) {
      if (len[a] < 2.0 * cut_cell)
        throw std::runtime_error("periodic axis " + std::to_string(a) +
                                 " is shorter than twice the interaction range (" +
                                 std::to_string(len[a]) + " m)");
      int nc = static_cast<int>(std::floor(len[a] / cut_cell));
      nc = std::min(nc, kMaxCellsPerAxis);
      if (nc < 3) nc = 1;  // a 1-cell axis uses the minimum image instead of the stencil
      grid_.n[a] = nc;
      grid_.origin[a] = lo[a];
      grid_.size[a] = len[a] / nc;
    } else {
      const double ext = bmax[a] - bmin[a];
      int nc = std::max(1, static_cast<int>(std::floor(ext / cut_cell)));
      nc = std::min(nc, kMaxCellsPerAxis);
      grid_.n[a] = nc;
      grid_.origin[a] = bmin[a];
      grid_.size[a] = std::max(ext / nc, cut_cell);
    }
  }
  // keep the total number of cells bounded by the particle count
  while (static_cast<double>(grid_.n[0]) * grid_.n[1] * grid_.n[2] > 8.0 * n + 64.0) {
    int a = 0;
    for (int b = 1; b < 3; ++b) if (grid_.n[b] > grid_.n[a]) a = b;
    grid_.n[a] = std::max(1, grid_.n[a] / 2);
    if (domain.periodic[a] && grid_.n[a] < 3) grid_.n[a] = 1;
    const double ext = domain.periodic[a] ? len[a] : std::max(bmax[a] - bmin[a], cut_cell);
    grid_.size[a] = std::max(ext / grid_.n[a], domain.periodic[a] ? 0.0 : cut_cell);
  }
  const std::size_t ncell = static_cast<std::size_t>(grid_.n[0]) * grid_.n[1] * grid_.n[2];
  grid_.cell_start.assign(ncell + 1, 0);
  sort_by_cell();

  const Vec3* x = particles.x.data();
  const double* r = particles.r.data();
  const double skin = params.skin;
  const auto& g = grid_;

  auto cell_of = [&](std::size_t k, int c[3]) {
    for (int a = 0; a < 3; ++a) {
      c[a] = static_cast<int>(std::floor((x[k][a] - g.origin[a]) / g.size[a]));
      c[a] = std::clamp(c[a], 0, g.n[a] - 1);
    }
  };
  // Visits candidate partners j > i of particle i with their periodic image shift.
  auto visit = [&](std::size_t i, auto&& emit) {
    int c[3];
    cell_of(i, c);
    int lo_[3], hi_[3];
    for (int a = 0; a < 3; ++a) {
      if (g.n[a] == 1) { lo_[a] = hi_[a] = 0; }
      else if (domain.periodic[a]) { lo_[a] = -1; hi_[a] = 1; }
      else { lo_[a] = (c[a] > 0) ? -1 : 0; hi_[a] = (c[a] < g.n[a] - 1) ? 1 : 0; }
    }
    for (int dz = lo_[2]; dz <= hi_[2]; ++dz)
      for (int dy = lo_[1]; dy <= hi_[1]; ++dy)
        for (int dx = lo_[0]; dx <= hi_[0]; ++dx) {
          const int d[3] = {dx, dy, dz};
          int cc[3];
          std::array<std::int8_t, 3> wrap{0, 0, 0};
          for (int a = 0; a < 3; ++a) {
            cc[a] = c[a] + d[a];
            if (cc[a] < 0) { cc[a] += g.n[a]; wrap[a] = -1; }
            else if (cc[a] >= g.n[a]) { cc[a] -= g.n[a]; wrap[a] = 1; }
          }
          const std::size_t cell = (static_cast<std::size_t>(cc[2]) * g.n[1] + cc[1]) * g.n[0] + cc[0];
          for (std::uint32_t q = g.cell_start[cell]; q < g.cell_start[cell + 1]; ++q) {
            const std::uint32_t j = g.cell_particles[q];
            if (j <= i) continue;
            std::array<std::int8_t, 3> s = wrap;
            Vec3 dxv = x[j] - x[i];
            for (int a = 0; a < 3; ++a) {
              if (!domain.periodic[a]) continue;
              if (g.n[a] == 1) s[a] = static_cast<std::int8_t>(-std::nearbyint(dxv[a] / len[a]));
              dxv[a] += s[a] * len[a];
            }
            const double cut = r[i] + r[j] + skin;
            if (dxv.squaredNorm() < cut * cut) emit(j, s);
          }
        }
  };

  pair_off_.assign(n + 1, 0);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t cnt = 0;
    visit(i, [&](std::uint32_t, const std::array<std::int8_t, 3>&) { ++cnt; });
    pair_off_[i + 1] = cnt;
  }
  for (std::size_t i = 0; i < n; ++i) pair_off_[i + 1] += pair_off_[i];
  const std::size_t np = pair_off_[n];
  pair_j_.resize(np);
  pair_shift_.resize(np);
  pair_hist_.assign(np, ContactHistory{});
  pair_f_.resize(np); pair_m_.resize(np); pair_n_.resize(np);
  pair_ai_.resize(np); pair_aj_.resize(np); pair_touch_.assign(np, 0);
  const auto& id = particles.id;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t p = pair_off_[i];
    visit(i, [&](std::uint32_t j, const std::array<std::int8_t, 3>& s) {
      pair_j_[p] = j;
      pair_shift_[p] = s;
      const ParticleId a = id[i], b = id[j];
      const HistoryEntry* e = find_entry(archive_, std::min(a, b), std::max(a, b));
      if (e) {
        if (a < b) pair_hist_[p] = e->h;
        else pair_hist_[p] = {-e->h.shear_force, -e->h.rolling_moment};
      }
      ++p;
    });
  }
  // reverse list
  rev_off_.assign(n + 1, 0);
  for (std::size_t p = 0; p < np; ++p) ++rev_off_[pair_j_[p] + 1];
  for (std::size_t i = 0; i < n; ++i) rev_off_[i + 1] += rev_off_[i];
  rev_pair_.resize(np);
  std::vector<std::uint32_t> fill(rev_off_.begin(), rev_off_.end() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) rev_pair_[fill[pair_j_[p]]++] = p;
}

void Simulation::build_wall_candidates() {
  const std::size_t n = particles.size();
  wc_off_.assign(n + 1, 0);
  if (walls.empty()) {
    wc_wall_.clear(); wc_hist_.clear(); wc_f_.clear(); wc_m_.clear(); wc_n_.clear();
    wc_a_.clear(); wc_touch_.clear();
    return;
  }
  auto near = [&](std::size_t k, std::size_t w) {
    const double cut = particles.r[k] + params.skin;
    return (walls[w].closest_point(particles.x[k]) - particles.x[k]).squaredNorm() < cut * cut;
  };
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t cnt = 0;
    for (std::size_t w = 0; w < walls.size(); ++w) cnt += near(k, w);
    wc_off_[k + 1] = wc_off_[k] + cnt;
  }
  const std::size_t nc = wc_off_[n];
  wc_wall_.resize(nc);
  wc_hist_.assign(nc, ContactHistory{});
  wc_f_.resize(nc); wc_m_.resize(nc); wc_n_.resize(nc); wc_a_.resize(nc); wc_touch_.assign(nc, 0);
  for (std::size_t k = 0; k < n; ++k) {
    std::uint32_t c = wc_off_[k];
    for (std::size_t w = 0; w < walls.size(); ++w) {
      if (!near(k, w)) continue;
      wc_wall_[c] = static_cast<std::uint16_t>(w);
      if (const HistoryEntry* e = find_entry(archive_, particles.id[k], -1 - ParticleId(w))) wc_hist_[c] = e->h;
      ++c;
    }
  }
}

void Simulation::rebuild() {
  archive_history();
  wrap_periodic();
  build_pairs();
  build_wall_candidates();
  archive_.clear();
  archived_ = false;
  x_build_ = particles.x;
  wall_build_.resize(walls.size());
  for (std::size_t k = 0; k < walls.size(); ++k) wall_build_[k] = walls[k].centre;
  box_build_ = domain.length(time_);
  force_rebuild_ = false;
  ++rebuilds_;
}

// ---------------------------------------------------------------- forces

void Simulation::compute_forces() {
  const std::size_t n = particles.size();
  const Vec3 len = domain.length(time_);
  const Vec3 lrate = domain.length_rate(time_);
  const double dt = params.dt;
  const ContactParams& cp = params.contact;
  const Vec3* x = particles.x.data();
  const Vec3* v = particles.v.data();
  const Vec3* w = particles.w.data();
  const double* r = particles.r.data();
  const double* m = particles.m.data();

  // Pass 1: every candidate pair, written to its own slot.
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 xi = x[i];
    const double ri = r[i];
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      const std::uint32_t j = pair_j_[p];
      const auto& s = pair_shift_[p];
      const Vec3 sh(s[0] * len[0], s[1] * len[1], s[2] * len[2]);
      const Vec3 d = x[j] + sh - xi;
      const double rs = ri + r[j];
      const double d2 = d.squaredNorm();
      if (d2 >= rs * rs) {
        pair_touch_[p] = 0;
        pair_hist_[p] = ContactHistory{};  // contact lost: the springs are released
        continue;
      }
      const double dist = std::sqrt(d2);
      ContactKinematics k;
      k.n = d / dist;
      k.overlap = rs - dist;
      const double ai = ri - 0.5 * k.overlap, aj = r[j] - 0.5 * k.overlap;
      const Vec3 vj = v[j] + Vec3(s[0] * lrate[0], s[1] * lrate[1], s[2] * lrate[2]);
      k.v_rel = (vj - w[j].cross(aj * k.n)) - (v[i] + w[i].cross(ai * k.n));
      k.w_rel = w[j] - w[i];
      k.m_eff = effective(m[i], m[j]);
      k.r_eff = effective(ri, r[j]);
      const ContactResult res = evaluate_contact(cp, k, dt, pair_hist_[p]);
      pair_touch_[p] = 1;
      pair_f_[p] = res.force;
      pair_m_[p] = res.moment;
      pair_n_[p] = k.n;
      pair_ai_[p] = ai;
      pair_aj_[p] = aj;
    }
    // particle–wall candidates of i
    for (std::uint32_t c = wc_off_[i]; c < wc_off_[i + 1]; ++c) {
      const Wall& wl = walls[wc_wall_[c]];
      const Vec3 d = wl.closest_point(xi) - xi;
      const double d2 = d.squaredNorm();
      if (d2 >= ri * ri) {
        wc_touch_[c] = 0;
        wc_hist_[c] = ContactHistory{};
        continue;
      }
      const double dist = std::sqrt(d2);
      ContactKinematics k;
      k.n = dist > 0.0 ? Vec3(d / dist) : Vec3(-wl.normal);
      k.overlap = ri - dist;
      const double ai = ri - 0.5 * k.overlap;
      k.v_rel = wl.velocity - (v[i] + w[i].cross(ai * k.n));
      k.w_rel = -w[i];
      k.m_eff = m[i];
      k.r_eff = ri;
      const ContactResult res = evaluate_contact(wall_params_[wc_wall_[c]], k, dt, wc_hist_[c]);
      wc_touch_[c] = 1;
      wc_f_[c] = res.force;
      wc_m_[c] = res.moment;
      wc_n_[c] = k.n;
      wc_a_[c] = ai;
    }
  }

  // Pass 2: per particle, in list order: force, torque (lever arm × force + rolling
  // moment), average stress (1/V)·Σ sym(arm ⊗ F) and coordination.
  coordination_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    Sym3 s;
    std::uint16_t z = 0;
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      if (!pair_touch_[p]) continue;
      const Vec3 arm = pair_ai_[p] * pair_n_[p];
      f += pair_f_[p];
      t += arm.cross(pair_f_[p]) + pair_m_[p];
      s.add_sym_outer(arm, pair_f_[p], 1.0);
      ++z;
    }
    for (std::uint32_t q = rev_off_[i]; q < rev_off_[i + 1]; ++q) {
      const std::uint32_t p = rev_pair_[q];
      if (!pair_touch_[p]) continue;
      const Vec3 arm = -pair_aj_[p] * pair_n_[p];  // x_c − x_j
      f -= pair_f_[p];
      t += arm.cross(-pair_f_[p]) - pair_m_[p];
      s.add_sym_outer(arm, pair_f_[p], -1.0);
      ++z;
    }
    for (std::uint32_t c = wc_off_[i]; c < wc_off_[i + 1]; ++c) {
      if (!wc_touch_[c]) continue;
      const Vec3 arm = wc_a_[c] * wc_n_[c];
      f += wc_f_[c];
      t += arm.cross(wc_f_[c]) + wc_m_[c];
      s.add_sym_outer(arm, wc_f_[c], 1.0);
      ++z;
    }
    s *= 1.0 / sphere_volume(r[i]);
    particles.f[i] = f;
    particles.t[i] = t;
    particles.stress[i] = s;
    coordination_[i] = z;
  }

  // Wall loads: serial, in particle order (fixed summation order).
  for (Wall& wl : walls) { wl.force.setZero(); wl.moment.setZero(); }
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t c = wc_off_[i]; c < wc_off_[i + 1]; ++c) {
      if (!wc_touch_[c]) continue;
      Wall& wl = walls[wc_wall_[c]];
      const Vec3 xc = x[i] + wc_a_[c] * wc_n_[c];
      wl.force -= wc_f_[c];
      wl.moment += (xc - wl.centre).cross(-wc_f_[c]) - wc_m_[c];
    }
}

// ---------------------------------------------------------------- integration

void Simulation::integrate() {
  const std::size_t n = particles.size();
  const double dt = params.dt, alpha = params.local_damping;
  const Vec3 g = params.gravity;
  auto& P = particles;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    if (P.fixed[i]) continue;
    Vec3 f = P.f[i] + P.m[i] * g;  // gravity on the physical mass
    Vec3 t = P.t[i];
    if (alpha > 0.0) {
      // PFC local damping: F_d = −α·|F_k|·sign(v_k), per component
      for (int a = 0; a < 3; ++a) {
        f[a] -= alpha * std::abs(f[a]) * sign_component(P.v[i][a]);
        t[a] -= alpha * std::abs(t[a]) * sign_component(P.w[i][a]);
      }
    }
    P.v[i] += (dt * P.inv_m[i]) * f;
    P.w[i] += (dt * P.inv_i[i]) * t;
    P.x[i] += dt * P.v[i];
  }
  for (Wall& wl : walls) wl.centre += dt * wl.velocity;
}

void Simulation::step() {
  if (!initialised_) init();
  if (needs_rebuild()) rebuild();
  compute_forces();
  integrate();
  ++steps_;
  time_ = static_cast<double>(steps_) * params.dt;
}

// ---------------------------------------------------------------- observables

std::vector<ContactRecord> Simulation::contacts() const {
  std::vector<ContactRecord> out;
  const std::size_t n = std::min(particles.size(), pair_off_.empty() ? 0 : pair_off_.size() - 1);
  if (archived_) return out;  // particle set changed since the last force pass
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      if (!pair_touch_[p]) continue;
      ContactRecord c;
      c.id_i = particles.id[i];
      c.id_j = particles.id[pair_j_[p]];
      c.normal = pair_n_[p];
      c.point = particles.x[i] + pair_ai_[p] * c.normal;
      c.fn = -pair_f_[p].dot(c.normal);
      c.ft = pair_f_[p] + c.fn * c.normal;
      c.moment = pair_m_[p];
      c.overlap = particles.r[i] - pair_ai_[p] + particles.r[pair_j_[p]] - pair_aj_[p];
      out.push_back(c);
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t q = wc_off_[i]; q < wc_off_[i + 1]; ++q) {
      if (!wc_touch_[q]) continue;
      ContactRecord c;
      c.id_i = particles.id[i];
      c.wall = wc_wall_[q];
      c.normal = wc_n_[q];
      c.point = particles.x[i] + wc_a_[q] * c.normal;
      c.fn = -wc_f_[q].dot(c.normal);
      c.ft = wc_f_[q] + c.fn * c.normal;
      c.moment = wc_m_[q];
      c.overlap = 2.0 * (particles.r[i] - wc_a_[q]);
      out.push_back(c);
    }
  return out;
}

double Simulation::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t k = 0; k < particles.size(); ++k) {
    const double m = particles.m[k], r = particles.r[k];
    e += 0.5 * m * particles.v[k].squaredNorm() + 0.5 * 0.4 * m * r * r * particles.w[k].squaredNorm();
  }
  return e;
}

}  // namespace crushbox
