// The neighbour list: cell grid and Verlet skin, candidate pairs cut into slabs for the
// deterministic parallel force pass, the particle–wall candidates, the skin criterion and
// the patch after crushes. It owns where the pairs are, not what they carry: per-pair
// history and results belong to PairForces, per-candidate wall history to WallContacts,
// and both follow the list through the Patch that patch() returns
// (docs/ARCHITECTURE.md, "Neighbour list", "Determinism").
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "crushbox/core/domain.hpp"
#include "crushbox/core/particles.hpp"
#include "crushbox/core/wall.hpp"

namespace crushbox {

class NeighbourList {
 public:
  // Candidate pairs (i, j > i by index) as flat structure of arrays, so that the pair law
  // runs over them in one loop GCC vectorises.
  struct Pairs {
    std::vector<std::uint32_t> i, j;
    // periodic image of j, −1/0/+1 box lengths per axis, two bits per axis (32-bit: the
    // lane width of the pair indices in the vector loop)
    std::vector<std::int32_t> shift;
    std::size_t size() const { return j.size(); }
  };
  // What a patch changed, for the owners of per-pair and per-candidate state: the listed
  // pairs with a crushed particle's slot (their history died with its id), by list, and
  // the crushed slots (their wall history died too). Appended pairs and wall candidates
  // come after the old ones and carry no history.
  struct Patch {
    std::vector<std::uint32_t> direct, cross, slots;
  };

  // The skin criterion: 2·(largest displacement + largest radius growth since the build)
  // + box deformation against the skin for pairs; displacement, growth and wall motion
  // for walls. True also before the first build and after a change of particle count.
  bool needs_rebuild(const Particles& P, const std::vector<Wall>& walls, const Vec3& box_length, double skin,
                     bool parallel) const;
  // A new search at box lengths `box` [m] from `box_lo` [m]: lays out the grid, sorts the
  // particles by cell if `sort` (Particles::permute), finds the pairs and wall candidates
  // within `skin` [m] and keeps the state the skin criterion compares against.
  void rebuild(Particles& P, const std::vector<Wall>& walls, const Domain& domain, const Vec3& box_lo,
               const Vec3& box, double skin, bool sort, bool parallel);

  // A crush (Simulation::note_fragments): slot k replaced in place, `count` particles
  // appended from `first_new`; the next patch() takes them into the list.
  void note_fragments(std::size_t k, const Vec3& parent_centre, std::size_t first_new, int count);
  bool patch_pending() const { return !fragments_.empty(); }
  // True for a slot crushed since the list was last updated.
  bool renewed(std::size_t k) const { return k < renewed_.size() && renewed_[k]; }
  // The list after the noted crushes, without a search.
  Patch patch(const Particles& P);

  bool built() const { return !pair_off_.empty(); }
  std::int64_t rebuild_count() const { return rebuilds_; }
  std::int64_t patch_count() const { return patches_; }

  // Direct pairs: j in i's slab or the next; slab s holds the pairs
  // direct_begin(slab_first(s)) .. direct_begin(slab_first(s + 1)).
  const Pairs& direct() const { return direct_; }
  // Cross pairs: the rest (periodic wrap-around between the first and last slab).
  const Pairs& cross() const { return cross_; }
  std::size_t slab_count() const { return slab_.size() - 1; }
  std::uint32_t slab_first(std::size_t s) const { return slab_[s]; }
  std::uint32_t direct_begin(std::size_t i) const { return pair_off_[i]; }
  // A particle's cross pairs in pair order: cross_refs()[cross_begin(i) .. cross_begin(i + 1)],
  // each 2·pair + 0 where the particle is i, + 1 where it is j.
  std::uint32_t cross_begin(std::size_t i) const { return xoff_[i]; }
  const std::vector<std::uint32_t>& cross_refs() const { return xref_; }
  // A particle's wall candidates: wall_index()[wall_begin(i) .. wall_begin(i + 1)], in
  // (particle, wall) order; wall_slots() particles have them.
  std::uint32_t wall_begin(std::size_t i) const { return wc_off_[i]; }
  const std::vector<std::uint16_t>& wall_index() const { return wc_wall_; }
  std::size_t wall_slots() const { return wc_off_.empty() ? 0 : wc_off_.size() - 1; }

  // Where the pair of slots i < j is listed: direct (cross = false) or cross, at `p`.
  bool find(std::uint32_t i, std::uint32_t j, bool& cross, std::size_t& p) const;

 private:
  void build_pairs(Particles& P, const Domain& domain, const Vec3& box_lo, const Vec3& box, double skin, bool sort,
                   bool parallel);
  void sort_by_cell(Particles& P, bool sort);
  void index_cross(std::size_t n);
  void build_wall_candidates(const Particles& P, const std::vector<Wall>& walls, double skin);

  struct Grid {
    std::array<int, 3> n{1, 1, 1};
    Vec3 origin = Vec3::Zero(), size = Vec3::Ones();                // [m]
    std::vector<std::uint32_t> cell_start, cell_particles;  // CSR of particle indices per cell
  } grid_;
  // The search's candidates, split at every build into direct_ (j in i's slab or the next;
  // slabs are contiguous ranges of the cell-sorted storage, slab_) and cross_ (the rest).
  std::vector<std::uint32_t> pair_off_;  // CSR of direct_ by i
  Pairs direct_, cross_;
  std::vector<std::uint32_t> slab_;        // slab boundaries, particle indices (S + 1)
  std::vector<std::uint32_t> xoff_, xref_;  // per particle, its cross pairs
  // the search's per-thread candidate buffers and their blocks of i (build_pairs)
  struct Candidate { std::uint32_t j; std::int32_t shift; };
  std::vector<std::vector<Candidate>> build_buf_;
  std::vector<std::size_t> build_block_;
  // particle–wall candidates, CSR by particle index
  std::vector<std::uint32_t> wc_off_;
  std::vector<std::uint16_t> wc_wall_;

  // state at the last rebuild, for the skin criterion
  std::vector<Vec3> x_build_;      // [m]
  std::vector<double> r_build_;    // [m]
  std::vector<Vec3> wall_build_;   // [m]
  Vec3 box_build_ = Vec3::Zero();  // [m]

  // crushes since the list was last updated, and their old slots
  struct Fragments { std::uint32_t slot, first_new, count; Vec3 parent_centre; };
  std::vector<Fragments> fragments_;
  std::vector<std::uint8_t> renewed_;
  std::int64_t rebuilds_ = 0, patches_ = 0;
};

}  // namespace crushbox
