#include "crushbox/core/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace crushbox {

namespace {

constexpr int kMaxCellsPerAxis = 1 << 10;

// Periodic image of a pair's second member, −1, 0 or +1 box lengths per axis, packed as
// two bits per axis (value + 1) into one 32-bit word: fewer bytes per pair in the kernel.
std::int32_t encode_shift(const std::array<std::int8_t, 3>& s) {
  return (s[0] + 1) | ((s[1] + 1) << 2) | ((s[2] + 1) << 4);
}

// The periodic image code of −s for the code of s (two bits per axis, value + 1).
std::int32_t negate_shift(std::int32_t code) {
  std::int32_t out = 0;
  for (int a = 0; a < 3; ++a) out |= (2 - ((code >> (2 * a)) & 3)) << (2 * a);
  return out;
}

void append(NeighbourList::Pairs& L, std::uint32_t a, std::uint32_t b, std::int32_t code) {
  L.i.push_back(a);
  L.j.push_back(b);
  L.shift.push_back(code);
}

void resize(NeighbourList::Pairs& L, std::size_t np) {
  L.i.resize(np);
  L.j.resize(np);
  L.shift.resize(np);
}

}  // namespace

bool NeighbourList::needs_rebuild(const Particles& P, const std::vector<Wall>& walls, const Vec3& box_length,
                                  double skin, bool parallel) const {
  if (x_build_.size() != P.size()) return true;
  double max_p2 = 0.0;
  const std::size_t n = P.size();
  const Vec3* x = P.x.data();
  const Vec3* xb = x_build_.data();
#pragma omp parallel for schedule(static) reduction(max : max_p2) if (parallel)
  for (std::size_t k = 0; k < n; ++k) max_p2 = std::max(max_p2, (x[k] - xb[k]).squaredNorm());
  const double max_p = std::sqrt(max_p2);
  // Radii that grew since the build (fragments) use up the skin like a displacement.
  double max_dr = 0.0;
  const double* r = P.r.data();
  const double* rb = r_build_.data();
#pragma omp parallel for schedule(static) reduction(max : max_dr) if (parallel)
  for (std::size_t k = 0; k < n; ++k) max_dr = std::max(max_dr, r[k] - rb[k]);
  double max_w = 0.0;
  for (std::size_t k = 0; k < walls.size(); ++k)
    max_w = std::max(max_w, (walls[k].centre - wall_build_[k]).norm());
  // Pairs: each side moved at most max_p, and a periodic image at most by the change in
  // box length. Walls: particle and wall together within the full skin.
  const double box_change = (box_length - box_build_).cwiseAbs().maxCoeff();
  return 2.0 * (max_p + max_dr) + box_change > skin || max_p + max_dr + max_w > skin;
}

void NeighbourList::sort_by_cell(Particles& particles, bool sort) {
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
  if (sort) {
    particles.permute(grid_.cell_particles);
    for (std::size_t k = 0; k < n; ++k) grid_.cell_particles[k] = static_cast<std::uint32_t>(k);
  }
}

void NeighbourList::build_pairs(Particles& particles, const Domain& domain, const Vec3& box_lo, const Vec3& len,
                                double skin, bool sorted, bool parallel) {
  const std::size_t n = particles.size();
  double rmax = 0.0;
  for (double r : particles.r) rmax = std::max(rmax, r);
  const double cut_cell = 2.0 * rmax + skin;

  // Grid layout: periodic axes span the box; open axes span the particles' bounding box.
  Vec3 bmin = Vec3::Constant(0.0), bmax = Vec3::Constant(0.0);
  if (n > 0) {
    bmin = bmax = particles.x[0];
    for (const Vec3& p : particles.x) { bmin = bmin.cwiseMin(p); bmax = bmax.cwiseMax(p); }
  }
  const Vec3& lo = box_lo;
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
  sort_by_cell(particles, sorted);

  const Vec3* x = particles.x.data();
  const double* r = particles.r.data();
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
#pragma omp parallel if (parallel)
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
#pragma omp parallel for schedule(static) if (parallel)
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
  resize(direct_, pair_off_[n]);
  resize(cross_, xoff[n]);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t t = 0; t < nthreads; ++t) {
    const auto& buf = build_buf_[t];
    std::size_t q = 0;
    for (std::size_t i = build_block_[t]; i < build_block_[t + 1]; ++i) {
      std::uint32_t pd = pair_off_[i], pc = xoff[i];
      const std::uint32_t total = (pair_off_[i + 1] - pair_off_[i]) + (xoff[i + 1] - xoff[i]);
      for (std::uint32_t k = 0; k < total; ++k, ++q) {
        const std::uint32_t j = buf[q].j;
        const bool direct = is_direct(i, j);
        Pairs& L = direct ? direct_ : cross_;
        const std::uint32_t p = direct ? pd++ : pc++;
        L.i[p] = static_cast<std::uint32_t>(i);
        L.j[p] = j;
        L.shift[p] = buf[q].shift;
      }
    }
  }
  index_cross(n);
}

// Per particle, its cross pairs in pair order (as i: 2p, as j: 2p + 1).
void NeighbourList::index_cross(std::size_t n) {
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
}

void NeighbourList::build_wall_candidates(const Particles& particles, const std::vector<Wall>& walls, double skin) {
  const std::size_t n = particles.size();
  wc_off_.assign(n + 1, 0);
  wc_wall_.clear();  // one pass: candidates in (particle, wall) order
  if (walls.empty()) return;
  auto near = [&](std::size_t k, std::size_t w) {
    const double cut = particles.r[k] + skin;
    return (walls[w].closest_point(particles.x[k]) - particles.x[k]).squaredNorm() < cut * cut;
  };
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t w = 0; w < walls.size(); ++w)
      if (near(k, w)) wc_wall_.push_back(static_cast<std::uint16_t>(w));
    wc_off_[k + 1] = static_cast<std::uint32_t>(wc_wall_.size());
  }
}

void NeighbourList::rebuild(Particles& P, const std::vector<Wall>& walls, const Domain& domain, const Vec3& box_lo,
                            const Vec3& box, double skin, bool sort, bool parallel) {
  build_pairs(P, domain, box_lo, box, skin, sort, parallel);
  build_wall_candidates(P, walls, skin);
  fragments_.clear();
  renewed_.clear();
  x_build_ = P.x;
  r_build_ = P.r;
  wall_build_.resize(walls.size());
  for (std::size_t k = 0; k < walls.size(); ++k) wall_build_[k] = walls[k].centre;
  box_build_ = box;
  ++rebuilds_;
}

bool NeighbourList::find(std::uint32_t i, std::uint32_t j, bool& cross, std::size_t& p) const {
  if (i + 1 < pair_off_.size())
    for (std::uint32_t q = pair_off_[i]; q < pair_off_[i + 1]; ++q)
      if (direct_.j[q] == j) { cross = false; p = q; return true; }
  for (std::size_t q = 0; q < cross_.size(); ++q)
    if (cross_.i[q] == i && cross_.j[q] == j) { cross = true; p = q; return true; }
  return false;
}

void NeighbourList::note_fragments(std::size_t k, const Vec3& parent_centre, std::size_t first_new, int count) {
  if (renewed_.size() <= k) renewed_.resize(k + 1, 0);
  renewed_[k] = 1;
  fragments_.push_back({static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(first_new),
                        static_cast<std::uint32_t>(count), parent_centre});
}

// The list after crushes, without a search. Every pair with a crushed particle's slot is
// reported in the Patch (its history died: the slot holds the first fragment now); each
// such pair (a, b) also stands for the pairs between all fragments of a and all of b,
// appended to cross_, with the siblings' pairs; the appended particles get the crushed
// one's wall candidates. Each
// fragment's skin reference is the crushed particle's, shifted by the fragment's offset
// o from its centre, with radius R_build − |o|: a sphere inside the crushed one's at the
// build, so the skin criterion covers the fragment as if it had been in the search.
NeighbourList::Patch NeighbourList::patch(const Particles& particles) {
  Patch out;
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
  auto add_pair = [&](std::uint32_t a, std::uint32_t b, std::int32_t code) {
    if (a < b) append(cross_, a, b, code);
    else append(cross_, b, a, negate_shift(code));
  };
  const std::size_t listed[2] = {direct_.size(), cross_.size()};  // appended pairs are new already
  for (int l = 0; l < 2; ++l) {
    const Pairs* L = l == 0 ? &direct_ : &cross_;
    std::vector<std::uint32_t>& renewed = l == 0 ? out.direct : out.cross;
    for (std::size_t p = 0; p < listed[l]; ++p) {
      const std::uint32_t a = L->i[p], b = L->j[p];
      if (group[a] < 0 && group[b] < 0) continue;
      renewed.push_back(static_cast<std::uint32_t>(p));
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
    out.slots.push_back(fr.slot);
  }
  // wall candidates of the appended slots, in slot order
  for (std::size_t k = n_old; k < n; ++k) {
    const std::uint32_t from = wc_parent[k - n_old];
    for (std::uint32_t c = wc_off_[from]; c < wc_off_[from + 1]; ++c) wc_wall_.push_back(wc_wall_[c]);
    wc_off_.push_back(static_cast<std::uint32_t>(wc_wall_.size()));
  }
  index_cross(n);
  fragments_.clear();
  renewed_.clear();
  ++patches_;
  return out;
}

}  // namespace crushbox
