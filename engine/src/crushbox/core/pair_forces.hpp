// The particle–particle force pass: the pair law over the neighbour list's pairs in one
// flat, branch-free loop per chunk of pairs (GCC vectorises it), each direct pair adding
// into both particles, each cross pair into its own result slot (CrossResult) for the
// gather. It owns what the pairs carry: dashpots, contact history, touching flags and the
// recorded contact geometry, parallel to NeighbourList::Pairs and kept in step with it
// through reset() after a rebuild and patched() after a patch
// (docs/ARCHITECTURE.md, "Step", "Determinism").
#pragma once
#include <cstdint>
#include <vector>

#include "crushbox/core/contact_archive.hpp"
#include "crushbox/core/neighbour_list.hpp"
#include "crushbox/core/particles.hpp"
#include "crushbox/physics/contact_law.hpp"

namespace crushbox {

class PairForces {
 public:
  // Per-pair state of one list, index for index with its NeighbourList::Pairs.
  struct PairState {
    // dashpot coefficients [N·s/m], from the inertial masses at the list update (masses do
    // not change between updates; radii may, so R̄ is computed in the kernel)
    std::vector<double> damp_n, damp_s;
    // contact history, acting on i: shear spring force [N], rolling moment [N·m]
    std::vector<double> hfx, hfy, hfz, hmx, hmy, hmz;
    std::vector<std::uint32_t> touch;  // touching in the last pass (32-bit: the kernel's lane width)
    // recorded steps only: force on i [N], unit normal, contact point at force time [m],
    // rolling moment on i [N·m], half the overlap δ/2 [m]
    std::vector<double> fx, fy, fz, nx, ny, nz, cx, cy, cz, mx, my, mz, half;

    std::size_t size() const { return touch.size(); }
    bool recorded() const { return half.size() == size(); }
    ContactHistory history_at(std::size_t p) const;
  };
  // What one cross pair gives its particles, summed per particle by add_cross: force on i
  // [N] (j gets −F), torques on i and on j [N·m], sym(n ⊗ F) [N] and the lever arms
  // a_i = R_i − δ/2, a_j = R_j − δ/2 [m] (a·sym(n ⊗ F) is the particle's stress·volume).
  struct CrossResult {
    Vec3 force, torque_i, torque_j;
    Sym3 sym;
    double ai, aj;
  };

  // After a rebuild: dashpots for every pair, history from the archive by id pair.
  void reset(const NeighbourList& list, const Particles& P, const ContactParams& cp, const ContactArchive& archive,
             bool parallel);
  // After a patch: the renewed and the appended pairs get fresh dashpots and no history.
  void patched(const NeighbourList& list, const Particles& P, const ContactParams& cp,
               const NeighbourList::Patch& patch);

  // Zeroes every particle's force, torque and stress, adds the direct pairs into both
  // particles (even slabs in parallel, then odd ones) and stores the cross pairs' results.
  // Box lengths [m] and their rates [m/s] place the periodic images.
  void compute(Particles& P, const NeighbourList& list, const Vec3& box_length, const Vec3& box_rate,
               const ContactParams& cp, double dt, bool record, bool parallel);
  // Adds particle i's cross pairs, in pair order, to its force [N], torque [N·m] and
  // stress·volume [N·m].
  void add_cross(const NeighbourList& list, std::size_t i, Vec3& f, Vec3& t, Sym3& s) const;

  const PairState& direct() const { return direct_; }
  const PairState& cross() const { return cross_; }
  // Non-zero history of the pairs whose slots were not crushed since the update, by id
  // pair (a < b), appended to `out`.
  void collect_history(const NeighbourList& list, const std::vector<ParticleId>& id,
                       std::vector<HistoryEntry>& out) const;

 private:
  PairState direct_, cross_;
  std::vector<CrossResult> cross_results_;
};

// s += a·sym, component by component (the gathers' one way of adding stress·volume).
inline void add_scaled(Sym3& s, double a, double xx, double yy, double zz, double yz, double xz, double xy) {
  s.xx += a * xx; s.yy += a * yy; s.zz += a * zz; s.yz += a * yz; s.xz += a * xz; s.xy += a * xy;
}

inline void PairForces::add_cross(const NeighbourList& list, std::size_t i, Vec3& f, Vec3& t, Sym3& s) const {
  const std::uint32_t* ref = list.cross_refs().data();
  for (std::uint32_t q = list.cross_begin(i); q < list.cross_begin(i + 1); ++q) {
    const CrossResult& x = cross_results_[ref[q] >> 1];
    const Sym3& n = x.sym;
    if (ref[q] & 1u) {
      f -= x.force;
      t += x.torque_j;
      add_scaled(s, x.aj, n.xx, n.yy, n.zz, n.yz, n.xz, n.xy);
    } else {
      f += x.force;
      t += x.torque_i;
      add_scaled(s, x.ai, n.xx, n.yy, n.zz, n.yz, n.xz, n.xy);
    }
  }
}

}  // namespace crushbox
