#include "crushbox/core/contact_archive.hpp"

#include <algorithm>
#include <utility>

namespace crushbox {

bool is_zero(const ContactHistory& h) {
  return h.shear_force.squaredNorm() == 0.0 && h.rolling_moment.squaredNorm() == 0.0;
}

void ContactArchive::store(std::vector<HistoryEntry> sorted) {
  entries_ = std::move(sorted);
  active_ = true;
}

void ContactArchive::restore(std::vector<HistoryEntry> entries) {
  for (auto& e : entries) {
    if (e.b >= 0 && e.a > e.b) {
      std::swap(e.a, e.b);
      e.h.shear_force = -e.h.shear_force;
      e.h.rolling_moment = -e.h.rolling_moment;
    }
  }
  std::sort(entries.begin(), entries.end(), entry_less);
  store(std::move(entries));
}

void ContactArchive::index() {
  const ParticleId top = entries_.empty() ? -1 : entries_.back().a;  // sorted by a first
  first_.assign(static_cast<std::size_t>(top + 2), 0);
  for (const HistoryEntry& e : entries_) ++first_[static_cast<std::size_t>(e.a) + 1];
  for (std::size_t k = 1; k < first_.size(); ++k) first_[k] += first_[k - 1];
}

// The entries of a are the range first_[a] .. first_[a + 1] (a handful).
const HistoryEntry* ContactArchive::find(ParticleId a, ParticleId b) const {
  if (a < 0 || static_cast<std::size_t>(a) + 1 >= first_.size()) return nullptr;
  for (std::uint32_t k = first_[a]; k < first_[a + 1]; ++k)
    if (entries_[k].b == b) return &entries_[k];
  return nullptr;
}

void ContactArchive::clear() {
  entries_.clear();
  first_.clear();
  active_ = false;
}

}  // namespace crushbox
