#include "crushbox/core/pair_forces.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>

namespace crushbox {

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

// Pair forces over the pairs begin .. end of one list, in chunks: the law into a
// PairChunk, then `use(chunk, p0, n)`.
template <class Use>
void for_pair_chunks(const PairKernelArgs& k, std::size_t begin, std::size_t end, bool record,
                     const ContactParams& cp, double dt, const Lane3& len, const Lane3& rate, Use&& use) {
  PairChunk c;
  for (std::size_t p0 = begin; p0 < end; p0 += PairChunk::kSize) {
    const int m = static_cast<int>(std::min(end - p0, static_cast<std::size_t>(PairChunk::kSize)));
    if (record) pair_kernel<true>(k, p0, m, cp, dt, len, rate, c);
    else pair_kernel<false>(k, p0, m, cp, dt, len, rate, c);
    use(c, p0, m);
  }
}

PairKernelArgs kernel_args(const Particles& P, const NeighbourList::Pairs& L, PairForces::PairState& S) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  return {P.x.data()->data(), P.v.data()->data(), P.w.data()->data(), P.r.data(), L.i.data(), L.j.data(),
          L.shift.data(), S.damp_n.data(), S.damp_s.data(), S.hfx.data(), S.hfy.data(), S.hfz.data(),
          S.hmx.data(), S.hmy.data(), S.hmz.data(), S.touch.data(), S.fx.data(), S.fy.data(), S.fz.data(),
          S.nx.data(), S.ny.data(), S.nz.data(), S.cx.data(), S.cy.data(), S.cz.data(), S.mx.data(),
          S.my.data(), S.mz.data(), S.half.data()};
}

void resize(PairForces::PairState& S, std::size_t np) {
  for (auto* a : {&S.damp_n, &S.damp_s}) a->resize(np);
  for (auto* a : {&S.hfx, &S.hfy, &S.hfz, &S.hmx, &S.hmy, &S.hmz}) a->resize(np, 0.0);
  S.touch.resize(np, 0);
  for (auto* a : {&S.fx, &S.fy, &S.fz, &S.nx, &S.ny, &S.nz, &S.cx, &S.cy, &S.cz, &S.mx, &S.my, &S.mz, &S.half})
    a->clear();
}

void ensure_records(PairForces::PairState& S) {
  const std::size_t np = S.size();
  if (S.recorded()) return;
  for (auto* a : {&S.fx, &S.fy, &S.fz, &S.nx, &S.ny, &S.nz, &S.cx, &S.cy, &S.cz, &S.mx, &S.my, &S.mz, &S.half})
    a->assign(np, 0.0);
}

void set_history_at(PairForces::PairState& S, std::size_t p, const ContactHistory& h, double sign) {
  S.hfx[p] = sign * h.shear_force.x(); S.hfy[p] = sign * h.shear_force.y(); S.hfz[p] = sign * h.shear_force.z();
  S.hmx[p] = sign * h.rolling_moment.x(); S.hmy[p] = sign * h.rolling_moment.y(); S.hmz[p] = sign * h.rolling_moment.z();
}

// Dashpots of the pair (a, b) on the inertial masses: the dashpot is a fraction of the
// critical damping of the oscillator the integrator sees (fragments carry an
// inertial-mass scale).
void set_dashpots(PairForces::PairState& S, std::size_t p, const Particles& P, std::uint32_t a, std::uint32_t b,
                  const ContactParams& cp) {
  const double m_eff = effective(P.mass_scale[a] * P.m[a], P.mass_scale[b] * P.m[b]);
  S.damp_n[p] = dashpot_coefficient(cp.beta_n, m_eff, cp.kn);
  S.damp_s[p] = dashpot_coefficient(cp.beta_s, m_eff, cp.ks);
}

}  // namespace

ContactHistory PairForces::PairState::history_at(std::size_t p) const {
  ContactHistory h;
  h.shear_force = Lane3(hfx[p], hfy[p], hfz[p]);
  h.rolling_moment = Lane3(hmx[p], hmy[p], hmz[p]);
  return h;
}

void PairForces::reset(const NeighbourList& list, const Particles& P, const ContactParams& cp,
                       const ContactArchive& archive, bool parallel) {
  const auto& id = P.id;
  for (int l = 0; l < 2; ++l) {
    const NeighbourList::Pairs& L = l == 0 ? list.direct() : list.cross();
    PairState& S = l == 0 ? direct_ : cross_;
    const std::size_t np = L.size();
    resize(S, 0);  // every pair starts from zero history and no touch
    resize(S, np);
#pragma omp parallel for schedule(static) if (parallel)
    for (std::size_t p = 0; p < np; ++p) {
      const std::uint32_t i = L.i[p], j = L.j[p];
      set_dashpots(S, p, P, i, j, cp);
      const ParticleId a = id[i], b = id[j];
      if (const HistoryEntry* e = archive.find(std::min(a, b), std::max(a, b)))
        set_history_at(S, p, e->h, a < b ? 1.0 : -1.0);
    }
  }
  cross_results_.assign(list.cross().size(), CrossResult{});
}

void PairForces::patched(const NeighbourList& list, const Particles& P, const ContactParams& cp,
                         const NeighbourList::Patch& patch) {
  for (int l = 0; l < 2; ++l) {
    const NeighbourList::Pairs& L = l == 0 ? list.direct() : list.cross();
    PairState& S = l == 0 ? direct_ : cross_;
    const std::size_t listed = S.size();
    for (std::uint32_t p : l == 0 ? patch.direct : patch.cross) {
      set_history_at(S, p, ContactHistory{}, 1.0);
      set_dashpots(S, p, P, L.i[p], L.j[p], cp);
    }
    if (L.size() == listed) continue;
    resize(S, L.size());  // appended pairs: no history
    for (std::size_t p = listed; p < L.size(); ++p) set_dashpots(S, p, P, L.i[p], L.j[p], cp);
  }
  cross_results_.assign(list.cross().size(), CrossResult{});
}

// One parallel region: the direct pairs slab by slab, even slabs, then odd ones, each pair
// adding into both of its particles (a slab's pairs reach its own slab and the next only);
// an even slab's task first zeroes the particles it and the next slab hold, so no thread
// waits for a zeroing pass. The cross pairs, each into its own result slot, fill the time
// a thread would wait: blocks taken from a shared counter while another thread is still in
// its even slabs, and the rest after the odd ones. Which thread computes a block cannot
// change its bytes (a slot has one writer); the slabs keep their static split, so each
// thread keeps its particles in its own cache. Pairs not touching add exact zeros and
// release their history.
void PairForces::compute(Particles& P, const NeighbourList& list, const Vec3& box_length, const Vec3& box_rate,
                         const ContactParams& cp, double dt, bool record, bool parallel) {
  const std::size_t n = P.size();
  double* __restrict f = P.f.data()->data();
  double* __restrict tq = P.t.data()->data();
  Sym3* __restrict s = P.stress.data();
  if (record) {  // before the threads: every slab writes into these
    ensure_records(direct_);
    ensure_records(cross_);
  }
  const Lane3 len = box_length, rate = box_rate;
  const PairKernelArgs kd = kernel_args(P, list.direct(), direct_), kc = kernel_args(P, list.cross(), cross_);
  const std::size_t nslab = list.slab_count();
  // particles appended by crushes since the build sit after the last slab, in cross pairs only
  const std::size_t slabbed = nslab > 0 ? list.slab_first(nslab) : 0;
  const std::uint32_t* pi = list.direct().i.data();
  const std::uint32_t* pj = list.direct().j.data();
  auto zero = [&](std::size_t a, std::size_t b) {
    for (std::size_t i = a; i < b; ++i) {
      P.f[i].setZero();
      P.t[i].setZero();
      P.stress[i] = Sym3{};
    }
  };
  // The pairs come sorted by i, each with j > i, so no other pair adds into i while its
  // run lasts: i's sums stay in registers through the run (the same additions in the same
  // order, so the same bits), and only j's are read and written per pair.
  auto add_direct = [&](const PairChunk& c, std::size_t p0, int m) {
    std::size_t cur = pi[p0];
    double fi[3], ti[3];
    Sym3 si;
    auto load = [&] {
      for (int k = 0; k < 3; ++k) { fi[k] = f[3 * cur + k]; ti[k] = tq[3 * cur + k]; }
      si = s[cur];
    };
    auto store = [&] {
      for (int k = 0; k < 3; ++k) { f[3 * cur + k] = fi[k]; tq[3 * cur + k] = ti[k]; }
      s[cur] = si;
    };
    load();
    for (int q = 0; q < m; ++q) {
      const std::size_t i = pi[p0 + q], j = pj[p0 + q], j3 = 3 * j;
      if (i != cur) {
        store();
        cur = i;
        load();
      }
      fi[0] += c.fx[q]; fi[1] += c.fy[q]; fi[2] += c.fz[q];
      f[j3] -= c.fx[q]; f[j3 + 1] -= c.fy[q]; f[j3 + 2] -= c.fz[q];
      ti[0] += c.tix[q]; ti[1] += c.tiy[q]; ti[2] += c.tiz[q];
      tq[j3] += c.tjx[q]; tq[j3 + 1] += c.tjy[q]; tq[j3 + 2] += c.tjz[q];
      add_scaled(si, c.ai[q], c.sxx[q], c.syy[q], c.szz[q], c.syz[q], c.sxz[q], c.sxy[q]);
      add_scaled(s[j], c.aj[q], c.sxx[q], c.syy[q], c.szz[q], c.syz[q], c.sxz[q], c.sxy[q]);
    }
    store();
  };
  auto slab = [&](std::size_t sl) {
    for_pair_chunks(kd, list.direct_begin(list.slab_first(sl)), list.direct_begin(list.slab_first(sl + 1)), record,
                    cp, dt, len, rate, add_direct);
  };
  const std::size_t nc = list.cross().size();
  CrossResult* __restrict xr = cross_results_.data();
  auto store_cross = [&](const PairChunk& c, std::size_t p0, int m) {
    for (int q = 0; q < m; ++q) {
      CrossResult& x = xr[p0 + q];
      x.force = Vec3(c.fx[q], c.fy[q], c.fz[q]);
      x.torque_i = Vec3(c.tix[q], c.tiy[q], c.tiz[q]);
      x.torque_j = Vec3(c.tjx[q], c.tjy[q], c.tjz[q]);
      x.sym = Sym3{c.sxx[q], c.syy[q], c.szz[q], c.syz[q], c.sxz[q], c.sxy[q]};
      x.ai = c.ai[q];
      x.aj = c.aj[q];
    }
  };
  constexpr std::size_t kBlock = 2 * PairChunk::kSize;  // small: a late block delays the barrier
  const std::size_t cross_blocks = (nc + kBlock - 1) / kBlock;
  auto cross_block = [&](std::size_t b) {
    for_pair_chunks(kc, b * kBlock, std::min(nc, (b + 1) * kBlock), record, cp, dt, len, rate, store_cross);
  };
  std::atomic<std::size_t> next_block{0};
  std::atomic<int> even_done{0};
#pragma omp parallel if (parallel)
  {
    const int team = omp_get_num_threads();
#pragma omp for schedule(static) nowait
    for (std::size_t sl = 0; sl < nslab; sl += 2) {
      zero(list.slab_first(sl), list.slab_first(std::min(sl + 2, nslab)));
      slab(sl);
    }
#pragma omp single nowait
    zero(slabbed, n);
    even_done.fetch_add(1, std::memory_order_acq_rel);
    while (even_done.load(std::memory_order_acquire) < team) {
      const std::size_t b = next_block.fetch_add(1, std::memory_order_relaxed);
      if (b >= cross_blocks) break;
      cross_block(b);
    }
#pragma omp barrier
#pragma omp for schedule(static) nowait
    for (std::size_t sl = 1; sl < nslab; sl += 2) slab(sl);
    for (std::size_t b; (b = next_block.fetch_add(1, std::memory_order_relaxed)) < cross_blocks;) cross_block(b);
  }
}

void PairForces::collect_history(const NeighbourList& list, const std::vector<ParticleId>& id,
                                 std::vector<HistoryEntry>& out) const {
  for (int l = 0; l < 2; ++l) {
    const NeighbourList::Pairs& L = l == 0 ? list.direct() : list.cross();
    const PairState& S = l == 0 ? direct_ : cross_;
    for (std::size_t p = 0; p < L.size(); ++p) {
      if (list.renewed(L.i[p]) || list.renewed(L.j[p])) continue;  // died with the crushed particle
      const ContactHistory h = S.history_at(p);
      if (is_zero(h)) continue;
      const ParticleId a = id[L.i[p]], b = id[L.j[p]];
      if (a < b) out.push_back({a, b, h});
      else out.push_back({b, a, {-h.shear_force, -h.rolling_moment}});
    }
  }
}

}  // namespace crushbox
