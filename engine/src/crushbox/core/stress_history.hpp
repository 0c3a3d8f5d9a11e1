// Each original particle's largest octahedral shear stress since the shear began, Q_i [Pa]:
// the stress history that Weibull survival exp(−(d/d0)³·(Q_i/q0)^m) reads (docs/spec.md §4
// note, docs/shear.md "Stress histories"). Recorded in unbreakable runs too, where no crush
// feeds back on the stresses, so that an unbreakable specimen says how many originals a
// group of strength q0 would crush without cascades. Observes only: it changes no state the
// dynamics read. No I/O.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

#include "crushbox/core/particles.hpp"
#include "crushbox/physics/crush_criterion.hpp"

namespace crushbox {

struct StressHistory {
  std::vector<ParticleId> id;     // the originals recorded, ascending
  std::vector<double> diameter;   // their diameters [m]
  std::vector<double> q_max;      // their largest octahedral shear stress so far [Pa]
  std::int64_t first_step = -1;   // the step after which the first stresses were read (-1: not begun)

  // Records every original (generation 0, not fixed) present now, with no stress seen yet.
  void begin(const Particles& P, std::int64_t step) {
    id.clear(); diameter.clear(); q_max.clear();
    std::vector<std::size_t> order;
    for (std::size_t k = 0; k < P.size(); ++k)
      if (P.generation[k] == 0 && !P.fixed[k]) order.push_back(k);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return P.id[a] < P.id[b]; });
    for (std::size_t k : order) { id.push_back(P.id[k]); diameter.push_back(2.0 * P.r[k]); q_max.push_back(0.0); }
    first_step = step;
    index();
  }
  // Restores a record (a checkpoint's).
  void restore(std::vector<ParticleId> ids, std::vector<double> d, std::vector<double> q, std::int64_t step) {
    id = std::move(ids); diameter = std::move(d); q_max = std::move(q); first_step = step;
    index();
  }
  // Takes the particles' current stresses (those of the step just computed) into the maxima;
  // a crushed original is gone from P and keeps the stress it crushed at.
  void update(const Particles& P) {
    for (std::size_t k = 0; k < P.size(); ++k) {
      const ParticleId pid = P.id[k];
      if (pid >= static_cast<ParticleId>(slot_.size()) || slot_[pid] < 0) continue;
      double& q = q_max[static_cast<std::size_t>(slot_[pid])];
      q = std::max(q, octahedral_shear_stress(P.stress[k]));
    }
  }
  bool active() const { return first_step >= 0; }

 private:
  std::vector<std::int64_t> slot_;  // by id: the row of an original, -1 for any other particle
  void index() {
    slot_.assign(id.empty() ? 0 : static_cast<std::size_t>(*std::max_element(id.begin(), id.end())) + 1, -1);
    for (std::size_t k = 0; k < id.size(); ++k) slot_[static_cast<std::size_t>(id[k])] = static_cast<std::int64_t>(k);
  }
};

}  // namespace crushbox
