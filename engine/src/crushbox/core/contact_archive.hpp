// Contact history by id pair, the form in which it outlives the neighbour list: archived
// before a rebuild, a particle change or a state save, and looked up by the pairs and wall
// candidates of the next build.
#pragma once
#include <cstdint>
#include <vector>

#include "crushbox/core/particles.hpp"
#include "crushbox/physics/contact_law.hpp"

namespace crushbox {

// One stored contact history, keyed by ids.
struct HistoryEntry {
  ParticleId a, b;   // b = -1 - wall index for wall contacts
  ContactHistory h;  // oriented as acting on a
};

bool is_zero(const ContactHistory& h);

// The sorted archive, with an index by the first id so that a rebuild finds each pair's
// history in O(1).
class ContactArchive {
 public:
  // True between archiving and the next build: the list is stale, the archive the truth.
  bool active() const { return active_; }
  const std::vector<HistoryEntry>& entries() const { return entries_; }

  // Takes entries sorted by (a, b) with a < b for pairs (what the list's history gives).
  void store(std::vector<HistoryEntry> sorted);
  // Takes entries in any order and orientation (a restored state): orients, sorts, stores.
  void restore(std::vector<HistoryEntry> entries);
  // Builds the index by a; call before the lookups of a build.
  void index();
  // The entry of (a, b), a < b for pairs, or null.
  const HistoryEntry* find(ParticleId a, ParticleId b) const;
  // After the build has taken what it needs.
  void clear();

 private:
  std::vector<HistoryEntry> entries_;  // sorted by (a, b)
  std::vector<std::uint32_t> first_;   // CSR of entries_ by a (index)
  bool active_ = false;
};

// Archive ordering: by (a, b).
inline bool entry_less(const HistoryEntry& x, const HistoryEntry& y) {
  return x.a < y.a || (x.a == y.a && x.b < y.b);
}

}  // namespace crushbox
