// Particle–wall contacts: the contact law at each of the neighbour list's wall candidates,
// per particle inside the gather, and the walls' loads summed from them serially. It owns
// what the candidates carry (history, touching flags, results) and the walls' contact
// parameters; a wall is body j with infinite mass and R̄ = R_i.
#pragma once
#include <cstdint>
#include <vector>

#include "crushbox/core/contact_archive.hpp"
#include "crushbox/core/neighbour_list.hpp"
#include "crushbox/core/particles.hpp"
#include "crushbox/core/wall.hpp"
#include "crushbox/physics/contact_law.hpp"

namespace crushbox {

class WallContacts {
 public:
  // One touching candidate's result: force and rolling moment on the particle [N], [N·m],
  // unit normal particle -> wall, contact point [m], lever arm a = R − δ/2 [m].
  struct Result {
    Vec3 force, moment, normal, point;
    double a;
  };

  // The walls' contact parameters: kn, ks and dashpots of the particle pairs, friction and
  // rolling friction of each wall.
  void set_walls(const std::vector<Wall>& walls, const ContactParams& contact);
  // After a rebuild: history from the archive by (particle id, wall index).
  void reset(const NeighbourList& list, const std::vector<ParticleId>& id, const ContactArchive& archive);
  // After a patch: the crushed slots' candidates lose their history, the appended ones start without.
  void patched(const NeighbourList& list, const NeighbourList::Patch& patch);

  // Adds the walls' contacts of particle i to its force [N], torque [N·m] and stress·volume
  // [N·m]; dt [s] for the shear spring. Writes only i's candidates (safe in parallel).
  void add(std::size_t i, const Particles& P, const std::vector<Wall>& walls, const NeighbourList& list, double dt,
           Vec3& f, Vec3& t, Sym3& s);
  // Each wall's force, moment about its centre and contact count, from the last add()s,
  // summed serially in candidate (particle) order.
  void sum_loads(std::vector<Wall>& walls, const NeighbourList& list) const;

  bool touching(std::size_t c) const { return touch_[c] != 0; }
  const Result& result(std::size_t c) const { return result_[c]; }
  // Non-zero history of the candidates whose slots were not crushed since the update,
  // keyed (particle id, −1 − wall index), appended to `out`.
  void collect_history(const NeighbourList& list, const std::vector<ParticleId>& id,
                       std::vector<HistoryEntry>& out) const;

 private:
  std::vector<ContactParams> wall_params_;
  // per candidate, index for index with NeighbourList::wall_index()
  std::vector<ContactHistory> hist_;
  std::vector<std::uint8_t> touch_;
  std::vector<Result> result_;
};

}  // namespace crushbox
