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

void Simulation::archive_history() {
  if (archived_) return;  // already archived since the last rebuild (particle change)
  archive_ = history();  // sorted by (a, b)
  archived_ = true;
}

std::vector<Simulation::HistoryEntry> Simulation::history() const {
  std::vector<HistoryEntry> out;
  if (archived_) return archive_;  // list is stale; the archive is the truth
  const auto& id = particles.id;
  const std::size_t n = std::min(particles.size(), pair_off_.empty() ? 0 : pair_off_.size() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      const ContactHistory h = pair_history_at(p);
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
    out = pair_history_at(p);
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
  // Radii that grew since the build (fragments) use up the skin like a displacement.
  double max_dr = 0.0;
  const double* r = particles.r.data();
  const double* rb = r_build_.data();
#pragma omp parallel for schedule(static) reduction(max : max_dr)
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
#pragma omp parallel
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
  for (std::size_t i = 0; i < n; ++i) pair_off_[i + 1] += pair_off_[i];
  const std::size_t np = pair_off_[n];
  for (auto* a : {&pair_i_, &pair_j_}) a->resize(np);
  pair_shift_.resize(np);
  for (auto* a : {&hfx_, &hfy_, &hfz_, &hmx_, &hmy_, &hmz_}) a->assign(np, 0.0);
  for (auto* a : {&pair_damp_n_, &pair_damp_s_}) a->resize(np);
  for (auto* a : {&pfx_, &pfy_, &pfz_, &ptx_, &pty_, &ptz_, &pqx_, &pqy_, &pqz_, &psxx_, &psyy_, &pszz_,
                  &psyz_, &psxz_, &psxy_, &phalf_, &pnx_, &pny_, &pnz_, &pcx_, &pcy_, &pcz_, &pmx_,
                  &pmy_, &pmz_})
    a->assign(np, 0.0);
  pair_touch_.assign(np, 0);
  const auto& id = particles.id;
  const std::size_t nblocks = build_buf_.size();
#pragma omp parallel for schedule(static)
  for (std::size_t t = 0; t < nblocks; ++t) {
    const auto& buf = build_buf_[t];
    std::size_t q = 0;
    for (std::size_t i = build_block_[t]; i < build_block_[t + 1]; ++i) {
      for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p, ++q) {
        const std::uint32_t j = buf[q].j;
        pair_i_[p] = static_cast<std::uint32_t>(i);
        pair_j_[p] = j;
        pair_shift_[p] = buf[q].shift;
        // inertial masses: the dashpot is a fraction of the critical damping of the
        // oscillator the integrator sees (fragments carry an inertial-mass scale)
        const double m_eff = effective(particles.mass_scale[i] * particles.m[i], particles.mass_scale[j] * particles.m[j]);
        pair_damp_n_[p] = dashpot_coefficient(params.contact.beta_n, m_eff, params.contact.kn);
        pair_damp_s_[p] = dashpot_coefficient(params.contact.beta_s, m_eff, params.contact.ks);
        const ParticleId a = id[i], b = id[j];
        if (const HistoryEntry* e = find_archived(std::min(a, b), std::max(a, b))) {
          const double sgn = a < b ? 1.0 : -1.0;
          hfx_[p] = sgn * e->h.shear_force.x(); hfy_[p] = sgn * e->h.shear_force.y(); hfz_[p] = sgn * e->h.shear_force.z();
          hmx_[p] = sgn * e->h.rolling_moment.x(); hmy_[p] = sgn * e->h.rolling_moment.y(); hmz_[p] = sgn * e->h.rolling_moment.z();
        }
      }
    }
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
  archive_history();
  index_archive();
  wrap_periodic();
  build_pairs();
  build_wall_candidates();
  archive_.clear();
  archive_first_.clear();
  archived_ = false;
  x_build_ = particles.x;
  r_build_ = particles.r;
  wall_build_.resize(walls.size());
  for (std::size_t k = 0; k < walls.size(); ++k) wall_build_[k] = walls[k].centre;
  box_build_ = domain.length(time_);
  force_rebuild_ = false;
  ++rebuilds_;
}

// ---------------------------------------------------------------- forces

ContactHistory Simulation::pair_history_at(std::size_t p) const {
  ContactHistory h;
  h.shear_force = Lane3(hfx_[p], hfy_[p], hfz_[p]);
  h.rolling_moment = Lane3(hmx_[p], hmy_[p], hmz_[p]);
  return h;
}

// The flat pair kernel (miniMD style): one contact per iteration, no branches, every
// array its own pointer, so GCC vectorises it with gathers from the particle arrays.
struct PairKernelArgs {
  const double *x, *v, *w, *r;
  const std::uint32_t *pi, *pj;
  const std::int32_t* shift;
  const double *dn, *ds;
  double *hfx, *hfy, *hfz, *hmx, *hmy, *hmz;
  double *fx, *fy, *fz, *tx, *ty, *tz, *qx, *qy, *qz;  // force on i, torque on i, torque on j
  double *sxx, *syy, *szz, *syz, *sxz, *sxy, *half;  // sym(n ⊗ F), δ/2
  double *nx, *ny, *nz, *cx, *cy, *cz, *mx, *my, *mz;  // records
  std::uint32_t* touch;
};

template <bool Record>
static void pair_kernel(const PairKernelArgs& a, int np, const ContactParams& cp_in, double dt, double lx,
                        double ly, double lz, double ux, double uy, double uz) {
  const double* __restrict x = a.x;
  const double* __restrict v = a.v;
  const double* __restrict w = a.w;
  const double* __restrict r = a.r;
  const std::uint32_t* __restrict pi = a.pi;
  const std::uint32_t* __restrict pj = a.pj;
  const std::int32_t* __restrict shift = a.shift;
  const double *__restrict dn = a.dn, *__restrict ds = a.ds;
  double *__restrict hfx = a.hfx, *__restrict hfy = a.hfy, *__restrict hfz = a.hfz;
  double *__restrict hmx = a.hmx, *__restrict hmy = a.hmy, *__restrict hmz = a.hmz;
  double *__restrict fx = a.fx, *__restrict fy = a.fy, *__restrict fz = a.fz;
  double *__restrict tx = a.tx, *__restrict ty = a.ty, *__restrict tz = a.tz;
  double *__restrict qx = a.qx, *__restrict qy = a.qy, *__restrict qz = a.qz;
  double *__restrict sxx = a.sxx, *__restrict syy = a.syy, *__restrict szz = a.szz;
  double *__restrict syz = a.syz, *__restrict sxz = a.sxz, *__restrict sxy = a.sxy;
  double *__restrict half = a.half;
  double *__restrict nx = a.nx, *__restrict ny = a.ny, *__restrict nz = a.nz;
  double *__restrict cx = a.cx, *__restrict cy = a.cy, *__restrict cz = a.cz;
  double *__restrict mx = a.mx, *__restrict my = a.my, *__restrict mz = a.mz;
  std::uint32_t* __restrict touch = a.touch;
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
    const double ai = ri - 0.5 * k.overlap, aj = rj - 0.5 * k.overlap;  // the gather recomputes these from δ/2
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
    tx[p] = t ? ti.x() : 0.0; ty[p] = t ? ti.y() : 0.0; tz[p] = t ? ti.z() : 0.0;
    qx[p] = t ? tj.x() : 0.0; qy[p] = t ? tj.y() : 0.0; qz[p] = t ? tj.z() : 0.0;
    sxx[p] = t ? n.x() * F.x() : 0.0;
    syy[p] = t ? n.y() * F.y() : 0.0;
    szz[p] = t ? n.z() * F.z() : 0.0;
    syz[p] = t ? 0.5 * (n.y() * F.z() + n.z() * F.y()) : 0.0;
    sxz[p] = t ? 0.5 * (n.x() * F.z() + n.z() * F.x()) : 0.0;
    sxy[p] = t ? 0.5 * (n.x() * F.y() + n.y() * F.x()) : 0.0;
    half[p] = t ? 0.5 * k.overlap : 0.0;
    if constexpr (Record) {
      nx[p] = t ? n.x() : 0.0; ny[p] = t ? n.y() : 0.0; nz[p] = t ? n.z() : 0.0;
      cx[p] = t ? x[i3] + ai * n.x() : 0.0;
      cy[p] = t ? x[i3 + 1] + ai * n.y() : 0.0;
      cz[p] = t ? x[i3 + 2] + ai * n.z() : 0.0;
      mx[p] = t ? res.moment.x() : 0.0; my[p] = t ? res.moment.y() : 0.0; mz[p] = t ? res.moment.z() : 0.0;
    }
    touch[p] = t;
  }
}

// Pass 1: every candidate pair, flat over the pair arrays, each writing only its own slot
// (so the loop vectorises and threads never share a slot). Pairs not touching get zero
// results and release their history.
void Simulation::compute_pair_forces(bool record) {
  const std::size_t np = pair_j_.size();
  const Vec3 len = domain.length(time_), lrate = domain.length_rate(time_);
  const double lx = len[0], ly = len[1], lz = len[2];
  const double ux = lrate[0], uy = lrate[1], uz = lrate[2];
  const double dt = params.dt;
  const ContactParams cp = params.contact;
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  const double* __restrict x = particles.x.data()->data();
  const double* __restrict v = particles.v.data()->data();
  const double* __restrict w = particles.w.data()->data();
  const double* __restrict r = particles.r.data();
  const std::uint32_t* __restrict pi = pair_i_.data();
  const std::uint32_t* __restrict pj = pair_j_.data();
  const double *__restrict dn = pair_damp_n_.data(), *__restrict ds = pair_damp_s_.data();
  double *__restrict hfx = hfx_.data(), *__restrict hfy = hfy_.data(), *__restrict hfz = hfz_.data();
  double *__restrict hmx = hmx_.data(), *__restrict hmy = hmy_.data(), *__restrict hmz = hmz_.data();
  std::uint32_t* __restrict touch = pair_touch_.data();

#pragma omp parallel for schedule(static)
  for (std::size_t b = 0; b < np; b += 256) {
    const int e = static_cast<int>(std::min(np, b + 256) - b);
    auto at = [b](std::vector<double>& v) { return v.data() + b; };
    PairKernelArgs k{x, v, w, r, pi + b, pj + b, pair_shift_.data() + b, dn + b, ds + b,
                     hfx + b, hfy + b, hfz + b, hmx + b, hmy + b, hmz + b,
                     at(pfx_), at(pfy_), at(pfz_), at(ptx_), at(pty_), at(ptz_), at(pqx_), at(pqy_), at(pqz_),
                     at(psxx_), at(psyy_), at(pszz_), at(psyz_), at(psxz_), at(psxy_), at(phalf_),
                     at(pnx_), at(pny_), at(pnz_), at(pcx_), at(pcy_), at(pcz_), at(pmx_), at(pmy_), at(pmz_),
                     touch + b};
    if (record) pair_kernel<true>(k, e, cp, dt, lx, ly, lz, ux, uy, uz);
    else pair_kernel<false>(k, e, cp, dt, lx, ly, lz, ux, uy, uz);
  }
}

void Simulation::add_pair_stress(Sym3& s, std::size_t p, double arm) const {
  s.xx += arm * psxx_[p]; s.yy += arm * psyy_[p]; s.zz += arm * pszz_[p];
  s.yz += arm * psyz_[p]; s.xz += arm * psxz_[p]; s.xy += arm * psxy_[p];
}

// Pass 2, per particle in a fixed order: its own pairs (as i), its wall candidates, then
// the pairs where it is j. Sums force, torque (lever arm × force + rolling moment) and
// the average stress (1/V)·Σ sym((x_c − x_p) ⊗ F); then the wall loads, serially.
void Simulation::compute_wall_forces_and_gather() {
  const std::size_t n = particles.size();
  const double dt = params.dt;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 xi = particles.x[i], vi = particles.v[i], wi = particles.w[i];
    const double ri = particles.r[i];
    Vec3 f = Vec3::Zero(), t = Vec3::Zero();
    Sym3 s;
    // Pairs that do not touch hold exact zeros, so they are summed without a branch.
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      f += Vec3(pfx_[p], pfy_[p], pfz_[p]);
      t += Vec3(ptx_[p], pty_[p], ptz_[p]);
      add_pair_stress(s, p, ri - phalf_[p]);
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
    for (std::uint32_t q = rev_off_[i]; q < rev_off_[i + 1]; ++q) {
      const std::uint32_t p = rev_pair_[q];
      f -= Vec3(pfx_[p], pfy_[p], pfz_[p]);
      t += Vec3(pqx_[p], pqy_[p], pqz_[p]);
      add_pair_stress(s, p, ri - phalf_[p]);  // here i is the pair's second member
    }
    s *= 1.0 / sphere_volume(ri);
    particles.f[i] = f;
    particles.t[i] = t;
    particles.stress[i] = s;
  }

  // Wall loads: serial, in particle order (fixed summation order); over the wall
  // candidates only, which are stored in particle order.
  for (Wall& wl : walls) { wl.force.setZero(); wl.moment.setZero(); }
  for (std::size_t c = 0; c < wc_wall_.size(); ++c) {
    if (!wc_touch_[c]) continue;
    Wall& wl = walls[wc_wall_[c]];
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
#pragma omp parallel for schedule(static)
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
  const std::size_t n = std::min(particles.size(), pair_off_.empty() ? 0 : pair_off_.size() - 1);
  if (archived_) return out;  // particle set changed since the last force pass
  if (!recorded_ && !pair_j_.empty())
    throw std::logic_error("contacts(): the last step kept no contact records (record_next_step())");
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t p = pair_off_[i]; p < pair_off_[i + 1]; ++p) {
      if (!pair_touch_[p]) continue;
      ContactRecord c;
      c.id_i = particles.id[i];
      c.id_j = particles.id[pair_j_[p]];
      c.normal = Vec3(pnx_[p], pny_[p], pnz_[p]);
      c.point = Vec3(pcx_[p], pcy_[p], pcz_[p]);
      const Vec3 fp(pfx_[p], pfy_[p], pfz_[p]);
      c.fn = -fp.dot(c.normal);
      c.ft = fp + c.fn * c.normal;
      // rolling moment = torque on i − lever arm × force
      c.moment = Vec3(pmx_[p], pmy_[p], pmz_[p]);
      c.overlap = 2.0 * phalf_[p];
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
  if (archived_ || pair_off_.size() != n + 1) return z;
  for (std::size_t p = 0; p < pair_j_.size(); ++p)
    if (pair_touch_[p]) { ++z[pair_i_[p]]; ++z[pair_j_[p]]; }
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
