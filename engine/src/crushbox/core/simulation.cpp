#include "crushbox/core/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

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

}  // namespace

// Looks up (a, b) in the sorted archive: the entries of a are the range archive_first_[a]
// .. archive_first_[a + 1] (a handful), so a rebuild finds each pair's history in O(1)
// instead of a binary search over every stored contact. Null if absent.
const Simulation::HistoryEntry* Simulation::find_archived(ParticleId a, ParticleId b) const {
  if (a < 0 || static_cast<std::size_t>(a) + 1 >= archive_first_.size()) return nullptr;
  for (std::uint32_t k = archive_first_[a]; k < archive_first_[a + 1]; ++k)
    if (archive_[k].b == b) return &archive_[k];
  return nullptr;
}

void Simulation::index_archive() {
  const ParticleId top = archive_.empty() ? -1 : archive_.back().a;  // sorted by a first
  archive_first_.assign(static_cast<std::size_t>(top + 2), 0);
  for (const HistoryEntry& e : archive_) ++archive_first_[static_cast<std::size_t>(e.a) + 1];
  for (std::size_t k = 1; k < archive_first_.size(); ++k) archive_first_[k] += archive_first_[k - 1];
}

namespace {

inline int sign_component(double x) { return (x > 0.0) - (x < 0.0); }

// Periodic image of a pair's second member, −1, 0 or +1 box lengths per axis, packed as
// two bits per axis (value + 1) into one 32-bit word: fewer bytes per pair in the kernel.
std::int32_t encode_shift(const std::array<std::int8_t, 3>& s) {
  return (s[0] + 1) | ((s[1] + 1) << 2) | ((s[2] + 1) << 4);
}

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
  if (!std::isfinite(dt)) throw std::invalid_argument("stable_time_step: no free particle to estimate it from");
  return safety * dt;
}

// ---------------------------------------------------------------- history by id

void Simulation::PairList::resize(std::size_t np) {
  for (auto* a : {&i, &j}) a->resize(np);
  shift.resize(np);
  for (auto* a : {&damp_n, &damp_s}) a->resize(np);
  for (auto* a : {&hfx, &hfy, &hfz, &hmx, &hmy, &hmz}) a->assign(np, 0.0);
  touch.assign(np, 0);
  for (auto* a : {&fx, &fy, &fz, &nx, &ny, &nz, &cx, &cy, &cz, &mx, &my, &mz, &half}) a->clear();
}

void Simulation::PairList::append(std::uint32_t a, std::uint32_t b, std::int32_t code, double dn, double ds) {
  i.push_back(a);
  j.push_back(b);
  shift.push_back(code);
  damp_n.push_back(dn);
  damp_s.push_back(ds);
  for (auto* h : {&hfx, &hfy, &hfz, &hmx, &hmy, &hmz}) h->push_back(0.0);
  touch.push_back(0);
  for (auto* r : {&fx, &fy, &fz, &nx, &ny, &nz, &cx, &cy, &cz, &mx, &my, &mz, &half}) r->clear();
}

void Simulation::PairList::ensure_records() {
  const std::size_t np = size();
  if (half.size() == np) return;
  for (auto* a : {&fx, &fy, &fz, &nx, &ny, &nz, &cx, &cy, &cz, &mx, &my, &mz, &half}) a->assign(np, 0.0);
}

ContactHistory Simulation::PairList::history_at(std::size_t p) const {
  ContactHistory h;
  h.shear_force = Lane3(hfx[p], hfy[p], hfz[p]);
  h.rolling_moment = Lane3(hmx[p], hmy[p], hmz[p]);
  return h;
}

void Simulation::PairList::set_history_at(std::size_t p, const ContactHistory& h, double sign) {
  hfx[p] = sign * h.shear_force.x(); hfy[p] = sign * h.shear_force.y(); hfz[p] = sign * h.shear_force.z();
  hmx[p] = sign * h.rolling_moment.x(); hmy[p] = sign * h.rolling_moment.y(); hmz[p] = sign * h.rolling_moment.z();
}

void Simulation::archive_history() {
  if (archived_) return;  // already archived since the last rebuild (particle change)
  archive_ = history();  // sorted by (a, b)
  archived_ = true;
}

std::vector<Simulation::HistoryEntry> Simulation::history() const {
  std::vector<HistoryEntry> out;
  if (archived_) return archive_;  // list is stale; the archive is the truth
  const auto& id = particles.id;
  // a crushed particle's contacts die with it (their slots hold its fragments now)
  auto renewed = [&](std::size_t k) { return k < renewed_.size() && renewed_[k]; };
  auto add_pairs = [&](const PairList& L) {
    for (std::size_t p = 0; p < L.size(); ++p) {
      if (renewed(L.i[p]) || renewed(L.j[p])) continue;
      const ContactHistory h = L.history_at(p);
      if (is_zero(h)) continue;
      const ParticleId a = id[L.i[p]], b = id[L.j[p]];
      if (a < b) out.push_back({a, b, h});
      else out.push_back({b, a, {-h.shear_force, -h.rolling_moment}});
    }
  };
  add_pairs(direct_);
  add_pairs(cross_);
  const std::size_t n = std::min(particles.size(), wc_off_.empty() ? 0 : wc_off_.size() - 1);
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t c = wc_off_[i]; c < wc_off_[i + 1]; ++c)
      if (!renewed(i) && !is_zero(wc_hist_[c])) out.push_back({id[i], -1 - ParticleId(wc_wall_[c]), wc_hist_[c]});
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
  if (ia < 0 || ib < 0 || archived_ || pair_off_.empty() || !fragments_.empty()) return false;
  const std::uint32_t i = static_cast<std::uint32_t>(std::min(ia, ib)), j = static_cast<std::uint32_t>(std::max(ia, ib));
  auto found = [&](const PairList& L, std::size_t p) {
    out = L.history_at(p);
    if (i != ia) { out.shear_force = -out.shear_force; out.rolling_moment = -out.rolling_moment; }
    return true;
  };
  if (i + 1 < pair_off_.size())
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p)
      if (direct_.j[p] == j) return found(direct_, p);
  for (std::size_t p = 0; p < cross_.size(); ++p)
    if (cross_.i[p] == i && cross_.j[p] == j) return found(cross_, p);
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
#pragma omp parallel for schedule(static) reduction(max : max_p2) if (parallel_)
  for (std::size_t k = 0; k < n; ++k) max_p2 = std::max(max_p2, (x[k] - xb[k]).squaredNorm());
  const double max_p = std::sqrt(max_p2);
  // Radii that grew since the build (fragments) use up the skin like a displacement.
  double max_dr = 0.0;
  const double* r = particles.r.data();
  const double* rb = r_build_.data();
#pragma omp parallel for schedule(static) reduction(max : max_dr) if (parallel_)
  for (std::size_t k = 0; k < n; ++k) max_dr = std::max(max_dr, r[k] - rb[k]);
  double max_w = 0.0;
  for (std::size_t k = 0; k < walls.size(); ++k)
    max_w = std::max(max_w, (walls[k].centre - wall_build_[k]).norm());
  // Pairs: each side moved at most max_p, and a periodic image at most by the change in
  // box length. Walls: particle and wall together within the full skin.
  const double box_change = (domain.length(time_) - box_build_).cwiseAbs().maxCoeff();
  return 2.0 * (max_p + max_dr) + box_change > params.skin || max_p + max_dr + max_w > params.skin;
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
  const bool sorted = params.sort_on_rebuild;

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
          std::uint32_t q0 = g.cell_start[cell];
          const std::uint32_t q1 = g.cell_start[cell + 1];
          // sorted storage: cell_particles[q] = q, so the partners j > i of a cell are a
          // contiguous tail and cells below i's hold none (the visit order is unchanged)
          if (sorted) {
            if (q1 <= i + 1) continue;
            q0 = std::max(q0, static_cast<std::uint32_t>(i + 1));
          }
          for (std::uint32_t q = q0; q < q1; ++q) {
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

  // One search pass: each thread collects the candidates of a contiguous block of i into
  // its own buffer; the blocks are then concatenated in i order, so the list is the same
  // whatever the thread count.
  pair_off_.assign(n + 1, 0);
#pragma omp parallel if (parallel_)
  {
#ifdef _OPENMP
    const std::size_t t = static_cast<std::size_t>(omp_get_thread_num()),
                      nt = static_cast<std::size_t>(omp_get_num_threads());
#else
    const std::size_t t = 0, nt = 1;
#endif
#pragma omp single
    {
      build_buf_.resize(nt);
      build_block_.assign(nt + 1, 0);
    }
    const std::size_t b = n * t / nt, e = n * (t + 1) / nt;
    auto& buf = build_buf_[t];
    buf.clear();
    for (std::size_t i = b; i < e; ++i) {
      const std::size_t before = buf.size();
      visit(i, [&](std::uint32_t j, const std::array<std::int8_t, 3>& s) { buf.push_back({j, encode_shift(s)}); });
      pair_off_[i + 1] = static_cast<std::uint32_t>(buf.size() - before);
    }
    build_block_[t] = b;
    if (t + 1 == nt) build_block_[nt] = n;
  }
  const std::size_t nthreads = build_buf_.size();
  // Slabs: S contiguous ranges of the cell-sorted storage with equal particle counts. A
  // slab at least one grid layer thick (along the slowest axis of the cell index) holds
  // every partner j > i of its particles except those in the next slab and, on a periodic
  // axis, the wrap-around ones; S a multiple of 4 keeps both phases' halves equal on 2 or
  // 4 threads. Unsorted storage or fewer than 5 layers: one slab (a serial pass).
  std::size_t nslab = 1;
  if (sorted && n > 0) {
    const int axis = g.n[2] > 1 ? 2 : (g.n[1] > 1 ? 1 : 0);
    const int layers = g.n[axis];
    if (layers >= 5) nslab = static_cast<std::size_t>(4 * ((layers - 1) / 4));
  }
  slab_.resize(nslab + 1);
  for (std::size_t s = 0; s <= nslab; ++s) slab_[s] = static_cast<std::uint32_t>(n * s / nslab);
  std::vector<std::uint32_t> slab_of(n);
  for (std::size_t s = 0; s < nslab; ++s)
    std::fill(slab_of.begin() + slab_[s], slab_of.begin() + slab_[s + 1], static_cast<std::uint32_t>(s));
  auto is_direct = [&](std::size_t i, std::uint32_t j) { return slab_of[j] - slab_of[i] <= 1u; };

  // Count each i's direct and cross candidates, then place them (i order, search order).
  std::vector<std::uint32_t> xoff(n + 1, 0);
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t t = 0; t < nthreads; ++t) {
    const auto& buf = build_buf_[t];
    std::size_t q = 0;
    for (std::size_t i = build_block_[t]; i < build_block_[t + 1]; ++i) {
      const std::uint32_t total = pair_off_[i + 1];
      std::uint32_t direct = 0;
      for (std::uint32_t k = 0; k < total; ++k, ++q) direct += is_direct(i, buf[q].j);
      pair_off_[i + 1] = direct;
      xoff[i + 1] = total - direct;
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    pair_off_[i + 1] += pair_off_[i];
    xoff[i + 1] += xoff[i];
  }
  direct_.resize(pair_off_[n]);
  cross_.resize(xoff[n]);
  const auto& id = particles.id;
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t t = 0; t < nthreads; ++t) {
    const auto& buf = build_buf_[t];
    std::size_t q = 0;
    for (std::size_t i = build_block_[t]; i < build_block_[t + 1]; ++i) {
      std::uint32_t pd = pair_off_[i], pc = xoff[i];
      const std::uint32_t total = (pair_off_[i + 1] - pair_off_[i]) + (xoff[i + 1] - xoff[i]);
      for (std::uint32_t k = 0; k < total; ++k, ++q) {
        const std::uint32_t j = buf[q].j;
        const bool direct = is_direct(i, j);
        PairList& L = direct ? direct_ : cross_;
        const std::uint32_t p = direct ? pd++ : pc++;
        L.i[p] = static_cast<std::uint32_t>(i);
        L.j[p] = j;
        L.shift[p] = buf[q].shift;
        // inertial masses: the dashpot is a fraction of the critical damping of the
        // oscillator the integrator sees (fragments carry an inertial-mass scale)
        const double m_eff = effective(particles.mass_scale[i] * particles.m[i], particles.mass_scale[j] * particles.m[j]);
        L.damp_n[p] = dashpot_coefficient(params.contact.beta_n, m_eff, params.contact.kn);
        L.damp_s[p] = dashpot_coefficient(params.contact.beta_s, m_eff, params.contact.ks);
        const ParticleId a = id[i], b = id[j];
        if (const HistoryEntry* e = find_archived(std::min(a, b), std::max(a, b)))
          L.set_history_at(p, e->h, a < b ? 1.0 : -1.0);
      }
    }
  }
  index_cross();
}

// Per particle, its cross pairs in pair order (as i: 2p, as j: 2p + 1), and their result slots.
void Simulation::index_cross() {
  const std::size_t n = particles.size();
  const std::size_t nc = cross_.size();
  xoff_.assign(n + 1, 0);
  for (std::size_t p = 0; p < nc; ++p) { ++xoff_[cross_.i[p] + 1]; ++xoff_[cross_.j[p] + 1]; }
  for (std::size_t i = 0; i < n; ++i) xoff_[i + 1] += xoff_[i];
  xref_.resize(2 * nc);
  std::vector<std::uint32_t> fill(xoff_.begin(), xoff_.end() - 1);
  for (std::size_t p = 0; p < nc; ++p) {
    xref_[fill[cross_.i[p]]++] = static_cast<std::uint32_t>(2 * p);
    xref_[fill[cross_.j[p]]++] = static_cast<std::uint32_t>(2 * p + 1);
  }
  for (auto* a : {&xfx_, &xfy_, &xfz_, &xtix_, &xtiy_, &xtiz_, &xtjx_, &xtjy_, &xtjz_, &xsxx_, &xsyy_, &xszz_,
                  &xsyz_, &xsxz_, &xsxy_, &xai_, &xaj_})
    a->assign(nc, 0.0);
}

void Simulation::build_wall_candidates() {
  const std::size_t n = particles.size();
  wc_off_.assign(n + 1, 0);
  if (walls.empty()) {
    wc_wall_.clear(); wc_hist_.clear(); wc_f_.clear(); wc_m_.clear(); wc_n_.clear(); wc_point_.clear();
    wc_a_.clear(); wc_touch_.clear();
    return;
  }
  auto near = [&](std::size_t k, std::size_t w) {
    const double cut = particles.r[k] + params.skin;
    return (walls[w].closest_point(particles.x[k]) - particles.x[k]).squaredNorm() < cut * cut;
  };
  wc_wall_.clear();  // one pass: candidates in (particle, wall) order
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (near(k, w)) wc_wall_.push_back(static_cast<std::uint16_t>(w));
    wc_off_[k + 1] = static_cast<std::uint32_t>(wc_wall_.size());
  }
  const std::size_t nc = wc_off_[n];
  wc_hist_.assign(nc, ContactHistory{});
  wc_f_.resize(nc); wc_m_.resize(nc); wc_n_.resize(nc); wc_point_.resize(nc); wc_a_.resize(nc);
  wc_touch_.assign(nc, 0);
  if (!archive_.empty())
    for (std::size_t k = 0; k < n; ++k)
      for (std::uint32_t c = wc_off_[k]; c < wc_off_[k + 1]; ++c)
        if (const HistoryEntry* e = find_archived(particles.id[k], -1 - ParticleId(wc_wall_[c]))) wc_hist_[c] = e->h;
}

void Simulation::rebuild() {
  parallel_ = particles.size() >= params.min_parallel_particles;
  archive_history();
  index_archive();
  wrap_periodic();
  build_pairs();
  build_wall_candidates();
  archive_.clear();
  archive_first_.clear();
  archived_ = false;
  fragments_.clear();
  renewed_.clear();
  x_build_ = particles.x;
  r_build_ = particles.r;
  wall_build_.resize(walls.size());
  for (std::size_t k = 0; k < walls.size(); ++k) wall_build_[k] = walls[k].centre;
  box_build_ = domain.length(time_);
  force_rebuild_ = false;
  ++rebuilds_;
}

void Simulation::note_fragments(std::size_t k, const Vec3& parent_centre, std::size_t first_new, int count) {
  if (renewed_.size() <= k) renewed_.resize(k + 1, 0);
  renewed_[k] = 1;
  fragments_.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first_new),
                        static_cast<std::uint32_t>(count), parent_centre});
}

namespace {
// The periodic image code of −s for the code of s (two bits per axis, value + 1).
std::int32_t negate_shift(std::int32_t code) {
  std::int32_t out = 0;
  for (int a = 0; a < 3; ++a) out |= (2 - ((code >> (2 * a)) & 3)) << (2 * a);
  return out;
}
}  // namespace

// The list after crushes, without a search. Every pair with a crushed particle's slot
// loses its history (it now holds the first fragment); each such pair (a, b) also stands
// for the pairs between all fragments of a and all of b, appended to cross_, with the
// siblings' pairs; the appended particles get the crushed one's wall candidates. Each
// fragment's skin reference is the crushed particle's, shifted by the fragment's offset
// o from its centre, with radius R_build − |o|: a sphere inside the crushed one's at the
// build, so the skin criterion covers the fragment as if it had been in the search.
void Simulation::patch_fragments() {
  const std::size_t n = particles.size();
  const std::size_t n_old = x_build_.size();
  std::vector<std::int32_t> group(n, -1);
  for (std::size_t g = 0; g < fragments_.size(); ++g) group[fragments_[g].slot] = static_cast<std::int32_t>(g);
  auto members = [&](std::uint32_t k, std::uint32_t out[5]) {
    out[0] = k;
    const std::int32_t g = group[k];
    if (g < 0) return 1;
    const Fragments& fr = fragments_[static_cast<std::size_t>(g)];
    for (std::uint32_t c = 0; c < fr.count; ++c) out[1 + c] = fr.first_new + c;
    return 1 + static_cast<int>(fr.count);
  };
  auto damping = [&](std::uint32_t a, std::uint32_t b, double& dn, double& ds) {
    const double m_eff = effective(particles.mass_scale[a] * particles.m[a], particles.mass_scale[b] * particles.m[b]);
    dn = dashpot_coefficient(params.contact.beta_n, m_eff, params.contact.kn);
    ds = dashpot_coefficient(params.contact.beta_s, m_eff, params.contact.ks);
  };
  auto add_pair = [&](std::uint32_t a, std::uint32_t b, std::int32_t code) {
    double dn, ds;
    damping(a, b, dn, ds);
    if (a < b) cross_.append(a, b, code, dn, ds);
    else cross_.append(b, a, negate_shift(code), dn, ds);
  };
  const std::size_t listed[2] = {direct_.size(), cross_.size()};  // appended pairs are new already
  for (int l = 0; l < 2; ++l) {
    PairList* L = l == 0 ? &direct_ : &cross_;
    for (std::size_t p = 0; p < listed[l]; ++p) {
      const std::uint32_t a = L->i[p], b = L->j[p];
      if (group[a] < 0 && group[b] < 0) continue;
      L->set_history_at(p, ContactHistory{}, 1.0);
      damping(a, b, L->damp_n[p], L->damp_s[p]);
      std::uint32_t ma[5], mb[5];
      const int na = members(a, ma), nb = members(b, mb);
      const std::int32_t code = L->shift[p];
      for (int u = 0; u < na; ++u)
        for (int v = 0; v < nb; ++v)
          if (u > 0 || v > 0) add_pair(ma[u], mb[v], code);
    }
  }
  constexpr std::int32_t kNoShift = 1 | (1 << 2) | (1 << 4);
  x_build_.resize(n);
  r_build_.resize(n);
  std::vector<std::uint32_t> wc_parent(n - n_old, 0);  // appended slot -> slot whose walls it takes
  for (const Fragments& fr : fragments_) {
    std::uint32_t m[5];
    const int nm = members(fr.slot, m);
    for (int u = 0; u < nm; ++u)
      for (int v = u + 1; v < nm; ++v) add_pair(m[u], m[v], kNoShift);
    const Vec3 xb = x_build_[fr.slot];
    const double rb = r_build_[fr.slot];
    for (int u = 0; u < nm; ++u) {
      const Vec3 o = particles.x[m[u]] - fr.parent_centre;
      x_build_[m[u]] = xb + o;
      r_build_[m[u]] = rb - o.norm();
      if (m[u] >= n_old) wc_parent[m[u] - n_old] = fr.slot;
    }
    for (std::uint32_t c = wc_off_[fr.slot]; c < wc_off_[fr.slot + 1]; ++c) wc_hist_[c] = ContactHistory{};
  }
  // wall candidates of the appended slots, in slot order
  for (std::size_t k = n_old; k < n; ++k) {
    const std::uint32_t from = wc_parent[k - n_old];
    for (std::uint32_t c = wc_off_[from]; c < wc_off_[from + 1]; ++c) wc_wall_.push_back(wc_wall_[c]);
    wc_off_.push_back(static_cast<std::uint32_t>(wc_wall_.size()));
  }
  const std::size_t nwc = wc_wall_.size();
  wc_hist_.resize(nwc, ContactHistory{});
  wc_f_.resize(nwc); wc_m_.resize(nwc); wc_n_.resize(nwc); wc_point_.resize(nwc); wc_a_.resize(nwc);
  wc_touch_.resize(nwc, 0);
  index_cross();
  fragments_.clear();
  renewed_.clear();
  parallel_ = particles.size() >= params.min_parallel_particles;
  ++patches_;
}

// ---------------------------------------------------------------- forces

namespace {

// What the pair law gives one chunk of pairs, on the stack (L1) between the vectorised law
// and the sums: force on i [N] (j gets −F), torques on i and on j (lever arm × force +
// rolling moment) [N·m], sym(n ⊗ F) [N] and the lever arms a_i = R_i − δ/2, a_j = R_j − δ/2
// [m] (a_i·sym(n ⊗ F) is the stress·volume of i, and of j with a_j, since (x_c − x_j) ⊗ (−F)
// = a_j·n ⊗ F). Exact zeros for pairs that do not touch.
struct PairChunk {
  static constexpr int kSize = 64;
  alignas(64) double fx[kSize], fy[kSize], fz[kSize];
  alignas(64) double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
  alignas(64) double sxx[kSize], syy[kSize], szz[kSize], syz[kSize], sxz[kSize], sxy[kSize];
  alignas(64) double ai[kSize], aj[kSize];
};

// The flat pair kernel (miniMD style): one contact per iteration, no branches, every
// array its own pointer, so GCC vectorises it with gathers from the particle arrays.
struct PairKernelArgs {
  const double *x, *v, *w, *r;
  const std::uint32_t *pi, *pj;
  const std::int32_t* shift;
  const double *dn, *ds;
  double *hfx, *hfy, *hfz, *hmx, *hmy, *hmz;
  std::uint32_t* touch;
  double *fx, *fy, *fz, *nx, *ny, *nz, *cx, *cy, *cz, *mx, *my, *mz, *half;  // records
};

template <bool Record>
void pair_kernel(const PairKernelArgs& a, std::size_t p0, int np, const ContactParams& cp_in, double dt,
                 const Lane3& len, const Lane3& rate, PairChunk& out) {
  const double* __restrict x = a.x;
  const double* __restrict v = a.v;
  const double* __restrict w = a.w;
  const double* __restrict r = a.r;
  const std::uint32_t* __restrict pi = a.pi + p0;
  const std::uint32_t* __restrict pj = a.pj + p0;
  const std::int32_t* __restrict shift = a.shift + p0;
  const double *__restrict dn = a.dn + p0, *__restrict ds = a.ds + p0;
  double *__restrict hfx = a.hfx + p0, *__restrict hfy = a.hfy + p0, *__restrict hfz = a.hfz + p0;
  double *__restrict hmx = a.hmx + p0, *__restrict hmy = a.hmy + p0, *__restrict hmz = a.hmz + p0;
  std::uint32_t* __restrict touch = a.touch + p0;
  double *__restrict fx = out.fx, *__restrict fy = out.fy, *__restrict fz = out.fz;
  double *__restrict tix = out.tix, *__restrict tiy = out.tiy, *__restrict tiz = out.tiz;
  double *__restrict tjx = out.tjx, *__restrict tjy = out.tjy, *__restrict tjz = out.tjz;
  double *__restrict sxx = out.sxx, *__restrict syy = out.syy, *__restrict szz = out.szz;
  double *__restrict syz = out.syz, *__restrict sxz = out.sxz, *__restrict sxy = out.sxy;
  double *__restrict oai = out.ai, *__restrict oaj = out.aj;
  const double lx = len.x(), ly = len.y(), lz = len.z(), ux = rate.x(), uy = rate.y(), uz = rate.z();
  const ContactParams cp = cp_in;  // a local copy: the stores below cannot alias it
#pragma GCC ivdep
  for (int p = 0; p < np; ++p) {
    // signed 32-bit indices: what the hardware gathers take
    const int i = static_cast<int>(pi[p]), j = static_cast<int>(pj[p]), i3 = 3 * i, j3 = 3 * j;
    const std::int32_t code = shift[p];  // two bits per axis, image − 1 in {0, 1, 2}
    const double shx = (code & 3) - 1, shy = ((code >> 2) & 3) - 1, shz = ((code >> 4) & 3) - 1;
    const Lane3 d(x[j3] + shx * lx - x[i3], x[j3 + 1] + shy * ly - x[i3 + 1], x[j3 + 2] + shz * lz - x[i3 + 2]);
    const double ri = r[i], rj = r[j];
    const double rs = ri + rj;
    const double d2 = d.squaredNorm();
    const bool t = d2 < rs * rs;
    const double dist = std::sqrt(d2);
    ContactKinematics k;
    k.n = d * (1.0 / dist);
    k.overlap = t ? rs - dist : 0.0;
    const double ai = ri - 0.5 * k.overlap, aj = rj - 0.5 * k.overlap;
    const Lane3 vi(v[i3], v[i3 + 1], v[i3 + 2]), wi(w[i3], w[i3 + 1], w[i3 + 2]);
    const Lane3 vj(v[j3] + shx * ux, v[j3 + 1] + shy * uy, v[j3 + 2] + shz * uz);
    const Lane3 wj(w[j3], w[j3 + 1], w[j3 + 2]);
    k.v_rel = (vj - wj.cross(aj * k.n)) - (vi + wi.cross(ai * k.n));
    k.w_rel = wj - wi;
    k.r_eff = effective(ri, rj);  // from the current radii: fragments grow between rebuilds
    ContactHistory h;
    h.shear_force = Lane3(hfx[p], hfy[p], hfz[p]);
    h.rolling_moment = Lane3(hmx[p], hmy[p], hmz[p]);
    const ContactResult res = evaluate_contact(cp, k, dn[p], ds[p], dt, h);
    // selects, not branches: a pair that does not touch has no force and no history
    hfx[p] = t ? h.shear_force.x() : 0.0; hfy[p] = t ? h.shear_force.y() : 0.0; hfz[p] = t ? h.shear_force.z() : 0.0;
    hmx[p] = t ? h.rolling_moment.x() : 0.0; hmy[p] = t ? h.rolling_moment.y() : 0.0; hmz[p] = t ? h.rolling_moment.z() : 0.0;
    // on i: F, lever arm a_i·n; on j: −F, lever arm −a_j·n, rolling moment −M
    const Lane3& n = k.n;
    const Lane3& F = res.force;
    const Lane3 nxf = n.cross(F);
    const Lane3 ti = ai * nxf + res.moment, tj = aj * nxf - res.moment;
    fx[p] = t ? F.x() : 0.0; fy[p] = t ? F.y() : 0.0; fz[p] = t ? F.z() : 0.0;
    tix[p] = t ? ti.x() : 0.0; tiy[p] = t ? ti.y() : 0.0; tiz[p] = t ? ti.z() : 0.0;
    tjx[p] = t ? tj.x() : 0.0; tjy[p] = t ? tj.y() : 0.0; tjz[p] = t ? tj.z() : 0.0;
    sxx[p] = t ? n.x() * F.x() : 0.0;
    syy[p] = t ? n.y() * F.y() : 0.0;
    szz[p] = t ? n.z() * F.z() : 0.0;
    syz[p] = t ? 0.5 * (n.y() * F.z() + n.z() * F.y()) : 0.0;
    sxz[p] = t ? 0.5 * (n.x() * F.z() + n.z() * F.x()) : 0.0;
    sxy[p] = t ? 0.5 * (n.x() * F.y() + n.y() * F.x()) : 0.0;
    oai[p] = ai;
    oaj[p] = aj;
    touch[p] = t;
    if constexpr (Record) {
      const std::size_t q = p0 + static_cast<std::size_t>(p);
      a.fx[q] = t ? F.x() : 0.0; a.fy[q] = t ? F.y() : 0.0; a.fz[q] = t ? F.z() : 0.0;
      a.nx[q] = t ? n.x() : 0.0; a.ny[q] = t ? n.y() : 0.0; a.nz[q] = t ? n.z() : 0.0;
      a.cx[q] = t ? x[i3] + ai * n.x() : 0.0;
      a.cy[q] = t ? x[i3 + 1] + ai * n.y() : 0.0;
      a.cz[q] = t ? x[i3 + 2] + ai * n.z() : 0.0;
      a.mx[q] = t ? res.moment.x() : 0.0; a.my[q] = t ? res.moment.y() : 0.0; a.mz[q] = t ? res.moment.z() : 0.0;
      a.half[q] = t ? 0.5 * k.overlap : 0.0;
    }
  }
}

void add_scaled(Sym3& s, double a, double xx, double yy, double zz, double yz, double xz, double xy) {
  s.xx += a * xx; s.yy += a * yy; s.zz += a * zz; s.yz += a * yz; s.xz += a * xz; s.xy += a * xy;
}

}  // namespace

// Pair forces over one list, in chunks: the law into a PairChunk, then `use(chunk, p0, n)`.
template <class Use>
void Simulation::for_pair_chunks(PairList& L, std::size_t begin, std::size_t end, bool record, Use&& use) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  const Lane3 len = domain.length(time_), rate = domain.length_rate(time_);
  const PairKernelArgs k{particles.x.data()->data(), particles.v.data()->data(), particles.w.data()->data(),
                         particles.r.data(), L.i.data(), L.j.data(), L.shift.data(), L.damp_n.data(),
                         L.damp_s.data(), L.hfx.data(), L.hfy.data(), L.hfz.data(), L.hmx.data(), L.hmy.data(),
                         L.hmz.data(), L.touch.data(), L.fx.data(), L.fy.data(), L.fz.data(), L.nx.data(),
                         L.ny.data(), L.nz.data(), L.cx.data(), L.cy.data(), L.cz.data(), L.mx.data(),
                         L.my.data(), L.mz.data(), L.half.data()};
  PairChunk c;
  for (std::size_t p0 = begin; p0 < end; p0 += PairChunk::kSize) {
    const int m = static_cast<int>(std::min(end - p0, static_cast<std::size_t>(PairChunk::kSize)));
    if (record) pair_kernel<true>(k, p0, m, params.contact, params.dt, len, rate, c);
    else pair_kernel<false>(k, p0, m, params.contact, params.dt, len, rate, c);
    use(c, p0, m);
  }
}

// Pass 1: the direct pairs slab by slab, even slabs in parallel, then odd ones; each pair
// adds into both of its particles (a slab's pairs reach its own slab and the next only).
// Then the cross pairs, each into its own result slot. Pairs not touching add exact zeros
// and release their history.
void Simulation::compute_pair_forces(bool record) {
  const std::size_t n = particles.size();
  double* __restrict f = particles.f.data()->data();
  double* __restrict tq = particles.t.data()->data();
  Sym3* __restrict s = particles.stress.data();
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t i = 0; i < n; ++i) {
    particles.f[i].setZero();
    particles.t[i].setZero();
    particles.stress[i] = Sym3{};
  }
  if (record) {  // before the threads: every slab writes into these
    direct_.ensure_records();
    cross_.ensure_records();
  }
  const std::size_t nslab = slab_.size() - 1;
  const std::uint32_t* pi = direct_.i.data();
  const std::uint32_t* pj = direct_.j.data();
  auto add_direct = [&](const PairChunk& c, std::size_t p0, int m) {
    for (int q = 0; q < m; ++q) {
      const std::size_t i = pi[p0 + q], j = pj[p0 + q], i3 = 3 * i, j3 = 3 * j;
      f[i3] += c.fx[q]; f[i3 + 1] += c.fy[q]; f[i3 + 2] += c.fz[q];
      f[j3] -= c.fx[q]; f[j3 + 1] -= c.fy[q]; f[j3 + 2] -= c.fz[q];
      tq[i3] += c.tix[q]; tq[i3 + 1] += c.tiy[q]; tq[i3 + 2] += c.tiz[q];
      tq[j3] += c.tjx[q]; tq[j3 + 1] += c.tjy[q]; tq[j3 + 2] += c.tjz[q];
      add_scaled(s[i], c.ai[q], c.sxx[q], c.syy[q], c.szz[q], c.syz[q], c.sxz[q], c.sxy[q]);
      add_scaled(s[j], c.aj[q], c.sxx[q], c.syy[q], c.szz[q], c.syz[q], c.sxz[q], c.sxy[q]);
    }
  };
  for (std::size_t phase = 0; phase < 2; ++phase) {
#pragma omp parallel for schedule(static) if (parallel_)
    for (std::size_t sl = phase; sl < nslab; sl += 2)
      for_pair_chunks(direct_, pair_off_[slab_[sl]], pair_off_[slab_[sl + 1]], record, add_direct);
  }
  const std::size_t nc = cross_.size();
  auto store_cross = [&](const PairChunk& c, std::size_t p0, int m) {
    for (int q = 0; q < m; ++q) {
      const std::size_t p = p0 + q;
      xfx_[p] = c.fx[q]; xfy_[p] = c.fy[q]; xfz_[p] = c.fz[q];
      xtix_[p] = c.tix[q]; xtiy_[p] = c.tiy[q]; xtiz_[p] = c.tiz[q];
      xtjx_[p] = c.tjx[q]; xtjy_[p] = c.tjy[q]; xtjz_[p] = c.tjz[q];
      xsxx_[p] = c.sxx[q]; xsyy_[p] = c.syy[q]; xszz_[p] = c.szz[q];
      xsyz_[p] = c.syz[q]; xsxz_[p] = c.sxz[q]; xsxy_[p] = c.sxy[q];
      xai_[p] = c.ai[q]; xaj_[p] = c.aj[q];
    }
  };
  constexpr std::size_t kBlock = 16 * PairChunk::kSize;
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t b = 0; b < nc; b += kBlock) for_pair_chunks(cross_, b, std::min(nc, b + kBlock), record, store_cross);
}

// Pass 2, per particle in a fixed order: its cross pairs, its wall candidates; then the
// stress divided by the particle volume, and the wall loads, serially.
void Simulation::compute_wall_forces_and_gather() {
  const std::size_t n = particles.size();
  const double dt = params.dt;
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 xi = particles.x[i], vi = particles.v[i], wi = particles.w[i];
    const double ri = particles.r[i];
    Vec3 f = particles.f[i], t = particles.t[i];
    Sym3 s = particles.stress[i];
    for (std::uint32_t q = xoff_[i]; q < xoff_[i + 1]; ++q) {
      const std::uint32_t p = xref_[q] >> 1;
      const Vec3 fp(xfx_[p], xfy_[p], xfz_[p]);
      if (xref_[q] & 1u) {
        f -= fp;
        t += Vec3(xtjx_[p], xtjy_[p], xtjz_[p]);
        add_scaled(s, xaj_[p], xsxx_[p], xsyy_[p], xszz_[p], xsyz_[p], xsxz_[p], xsxy_[p]);
      } else {
        f += fp;
        t += Vec3(xtix_[p], xtiy_[p], xtiz_[p]);
        add_scaled(s, xai_[p], xsxx_[p], xsyy_[p], xszz_[p], xsyz_[p], xsxz_[p], xsxy_[p]);
      }
    }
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
      const Vec3 nv = k.n;
      k.v_rel = Vec3(wl.velocity - (vi + wi.cross(ai * nv)));
      k.w_rel = Vec3(-wi);
      k.m_eff = particles.mass_scale[i] * particles.m[i];
      k.r_eff = ri;
      const ContactResult res = evaluate_contact(wall_params_[wc_wall_[c]], k, dt, wc_hist_[c]);
      const Vec3 fw = res.force;
      f += fw;
      t += ai * nv.cross(fw) + Vec3(res.moment);
      s.add_sym_outer(nv, fw, ai);
      wc_touch_[c] = 1;
      wc_f_[c] = fw;
      wc_m_[c] = res.moment;
      wc_n_[c] = nv;
      wc_a_[c] = ai;
      wc_point_[c] = xi + ai * nv;
    }
    s *= 1.0 / sphere_volume(ri);
    particles.f[i] = f;
    particles.t[i] = t;
    particles.stress[i] = s;
  }

  // Wall loads: serial, in particle order (fixed summation order); over the wall
  // candidates only, which are stored in particle order.
  for (Wall& wl : walls) { wl.force.setZero(); wl.moment.setZero(); wl.contacts = 0; }
  for (std::size_t c = 0; c < wc_wall_.size(); ++c) {
    if (!wc_touch_[c]) continue;
    Wall& wl = walls[wc_wall_[c]];
    ++wl.contacts;
    wl.force -= wc_f_[c];
    wl.moment += (wc_point_[c] - wl.centre).cross(-wc_f_[c]) - wc_m_[c];
  }
}

// ---------------------------------------------------------------- integration

void Simulation::integrate() {
  const std::size_t n = particles.size();
  const double dt = params.dt, alpha = params.local_damping;
  const Vec3 g = params.gravity;
  const DampingFrame frame = params.damping_frame;
  auto& P = particles;
  damping_w_.assign(alpha > 0.0 ? n : 0, 0.0);
#pragma omp parallel for schedule(static) if (parallel_)
  for (std::size_t i = 0; i < n; ++i) {
    if (P.fixed[i]) continue;
    Vec3 f = P.f[i] + P.m[i] * g;  // gravity on the physical mass
    Vec3 t = P.t[i];
    if (alpha > 0.0) {
      // PFC local damping: F_d = −α·|F_k|·sign(v_k − v_ref,k), per component (v_ref = 0
      // unless the damping frame is split, see DampingFrame)
      const Vec3 vr = P.v[i] - frame.reference(P.x[i]);
      Vec3 fd, td;
      for (int a = 0; a < 3; ++a) {
        fd[a] = -alpha * std::abs(f[a]) * sign_component(vr[a]);
        td[a] = -alpha * std::abs(t[a]) * sign_component(P.w[i][a]);
      }
      f += fd;
      t += td;
      const Vec3 v0 = P.v[i], w0 = P.w[i];
      P.v[i] += (dt * P.inv_m[i]) * f;
      P.w[i] += (dt * P.inv_i[i]) * t;
      damping_w_[i] = 0.5 * dt * (fd.dot(v0 + P.v[i]) + td.dot(w0 + P.w[i]));
    } else {
      P.v[i] += (dt * P.inv_m[i]) * f;
      P.w[i] += (dt * P.inv_i[i]) * t;
    }
    P.x[i] += dt * P.v[i];
  }
  double w = 0.0;
  for (double wi : damping_w_) w += wi;
  damping_work_ = w;
  for (Wall& wl : walls) wl.centre += dt * wl.velocity;
}

void Simulation::step() {
  if (!initialised_) init();
  if (!fragments_.empty() && !force_rebuild_ && !archived_) patch_fragments();
  if (needs_rebuild()) rebuild();
  const bool record = params.record_contacts || record_next_;
  compute_pair_forces(record);
  compute_wall_forces_and_gather();
  recorded_ = record;
  record_next_ = false;
  integrate();
  ++steps_;
  time_ = static_cast<double>(steps_) * params.dt;
}

// ---------------------------------------------------------------- observables

std::vector<ContactRecord> Simulation::contacts() const {
  std::vector<ContactRecord> out;
  const std::size_t n = std::min(particles.size(), wc_off_.empty() ? 0 : wc_off_.size() - 1);
  if (archived_) return out;  // particle set changed since the last force pass
  if (!recorded_ && direct_.size() + cross_.size() > 0)
    throw std::logic_error("contacts(): the last step kept no contact records (record_next_step())");
  for (const PairList* L : {&direct_, &cross_}) {
    for (std::size_t p = 0; p < L->size(); ++p) {
      if (!L->touch[p]) continue;
      ContactRecord c;
      c.id_i = particles.id[L->i[p]];
      c.id_j = particles.id[L->j[p]];
      c.normal = Vec3(L->nx[p], L->ny[p], L->nz[p]);
      c.point = Vec3(L->cx[p], L->cy[p], L->cz[p]);
      const Vec3 fp(L->fx[p], L->fy[p], L->fz[p]);
      c.fn = -fp.dot(c.normal);
      c.ft = fp + c.fn * c.normal;
      c.moment = Vec3(L->mx[p], L->my[p], L->mz[p]);
      c.overlap = 2.0 * L->half[p];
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
      c.point = wc_point_[q];
      c.fn = -wc_f_[q].dot(c.normal);
      c.ft = wc_f_[q] + c.fn * c.normal;
      c.moment = wc_m_[q];
      c.overlap = 2.0 * (particles.r[i] - wc_a_[q]);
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
  if (archived_ || wc_off_.size() != n + 1) return z;
  for (const PairList* L : {&direct_, &cross_})
    for (std::size_t p = 0; p < L->size(); ++p)
      if (L->touch[p]) { ++z[L->i[p]]; ++z[L->j[p]]; }
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t c = wc_off_[i]; c < wc_off_[i + 1]; ++c) z[i] += wc_touch_[c];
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
