#include "crushbox/core/fragment_replacement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace crushbox {

void Fragmentation::set_strength(ParticleId id, double diameter) {
  const auto k = static_cast<std::size_t>(id);
  if (strength_.size() <= k) strength_.resize(k + 1, std::numeric_limits<double>::quiet_NaN());
  strength_[k] = particle_strength(params.strength, params.seed, id, diameter);
}

void Fragmentation::set_growing(ParticleId id, std::int64_t event) {
  const auto k = static_cast<std::size_t>(id);
  if (growing_event_.size() <= k) growing_event_.resize(k + 1, -1);
  growing_event_[k] = event;
}

void Fragmentation::init(const Particles& P) {
  strength_.assign(static_cast<std::size_t>(P.next_id()), std::numeric_limits<double>::quiet_NaN());
  growing_event_.assign(static_cast<std::size_t>(P.next_id()), -1);
  for (std::size_t k = 0; k < P.size(); ++k) set_strength(P.id[k], 2.0 * P.r[k]);
  for (const GrowingChild& g : growing) {
    set_growing(g.id, g.event);
    set_strength(g.id, 2.0 * g.r1);  // children draw at their final size
  }
}

int Fragmentation::crush_and_grow(Simulation& sim, double displacement) {
  Particles& P = sim.particles;
  int crushed = 0;
  if (params.check_every > 0 && sim.step_count() % params.check_every == 0) {
    struct Candidate {
      ParticleId id;
      double q;
    };
    std::vector<Candidate> hits;
    for (std::size_t k = 0; k < P.size(); ++k) {
      if (P.fixed[k] || is_growing(P.id[k])) continue;
      const double q = octahedral_shear_stress(P.stress[k]);
      if (should_crush(q, strength(P.id[k]), 2.0 * P.r[k], params.d_lim)) hits.push_back({P.id[k], q});
    }
    if (!hits.empty()) {
      std::sort(hits.begin(), hits.end(), [](const Candidate& a, const Candidate& b) { return a.id < b.id; });
      for (const Candidate& c : hits) crush(sim, static_cast<std::size_t>(P.index_of(c.id)), c.q, displacement);
      crushed = static_cast<int>(hits.size());
    }
  }
  grow(sim);
  return crushed;
}

void Fragmentation::crush(Simulation& sim, std::size_t k, double q, double displacement) {
  Particles& P = sim.particles;
  const ParticleId pid = P.id[k];
  const SphereState parent{P.x[k], P.v[k], P.w[k], P.r[k], P.m[k]};
  CrushEvent ev;
  ev.step = sim.step_count();
  ev.displacement = displacement;
  ev.parent = pid;
  ev.position = parent.x;
  ev.diameter = 2.0 * parent.r;
  ev.q = q;
  ev.q_lim = strength(pid);
  ev.generation = P.generation[k];
  ev.ke_parent = sphere_kinetic_energy(parent.m, parent.r, parent.v, parent.w);
  const double scale = P.mass_scale[k] * (params.inertial_mass_scaling ? 4.0 : 1.0);
  const double r1 = fragment_final_radius(parent.r);
  const std::array<SphereState, 4> kids = apollonian_children(parent, fragment_rotation(params.seed, pid));
  const std::size_t first_new = P.size();

  const auto event = static_cast<std::int64_t>(events.size());
  for (int c = 0; c < 4; ++c) {
    ParticleInit init;
    init.position = kids[c].x;
    init.velocity = kids[c].v;
    init.spin = kids[c].w;
    init.radius = kids[c].r;
    init.mass = kids[c].m;  // exactly m/4
    init.mass_scale = scale;
    init.parent = pid;
    init.generation = ev.generation + 1;
    // the first child takes the parent's slot, the others are appended (Simulation::note_fragments)
    const ParticleId cid = c == 0 ? P.replace(pid, init) : P.add(init);
    ev.children[c] = cid;
    ev.ke_birth += sphere_kinetic_energy(kids[c].m, kids[c].r, kids[c].v, kids[c].w);
    set_strength(cid, 2.0 * r1);
    set_growing(cid, event);
    growing.push_back({cid, 0, kids[c].r, r1, event});
  }
  ev.growing = 4;
  events.push_back(ev);
  sim.note_fragments(k, parent.x, first_new, 3);
}

void Fragmentation::grow(Simulation& sim) {
  if (growing.empty()) return;
  Particles& P = sim.particles;
  bool finished = false;
  std::int64_t last_event = -1;
  for (GrowingChild& g : growing) {
    const auto k = static_cast<std::size_t>(P.index_of(g.id));
    const Sym3& s = P.stress[k];
    const double pressure = -mean_stress(s);  // compression positive [Pa]
    CrushEvent& ev = events[static_cast<std::size_t>(g.event)];
    // Born in this call (stress still zero, the first step runs at the birth radius), or
    // paused by its stress: no growth in the coming step.
    const bool born_now = ev.step == sim.step_count();
    if (!born_now && pressure <= params.growth_stress_limit) {
      ++g.progress;
      const double r_old = P.r[k];
      const double r_new = growth_radius(g.r0, g.r1, g.progress, params.growth_steps, params.ramp);
      // Work of the growth on the child's contacts in the coming step: every contact's
      // overlap grows by Δr, so ΔW = Δr·Σ F_n. Σ F_n from the stress of the last step:
      // V·tr σ = Σ_c (x_c − x_p)·F_c = −Σ_c a_c·F_n,c with lever arms a_c ≈ r.
      const double sum_fn = std::max(0.0, 3.0 * pressure * sphere_volume(r_old) / r_old);
      ev.growth_work += (r_new - r_old) * sum_fn;
      P.set_radius(k, r_new);
    }
    if (g.progress >= params.growth_steps) {
      set_growing(g.id, -1);
      --ev.growing;
      finished = true;
    }
    if (g.event != last_event) {  // once per event: the children's kinetic energy now
      last_event = g.event;
      double ke = 0.0;
      for (ParticleId c : ev.children) {
        const std::int64_t i = P.index_of(c);
        if (i >= 0) ke += sphere_kinetic_energy(P.m[i], P.r[i], P.v[i], P.w[i]);
      }
      ev.ke_injected = std::max(ev.ke_injected, ke - ev.ke_birth);
    }
  }
  if (finished)
    growing.erase(std::remove_if(growing.begin(), growing.end(),
                                 [&](const GrowingChild& g) { return !is_growing(g.id); }),
                  growing.end());
}

void Fragmentation::sample_overlaps(const Simulation& sim) {
  if (growing.empty()) return;
  const Particles& P = sim.particles;
  auto update = [&](ParticleId id, double overlap) {
    if (id < 0 || !is_growing(id)) return;
    CrushEvent& ev = events[static_cast<std::size_t>(growing_event_[static_cast<std::size_t>(id)])];
    ev.max_overlap_ratio = std::max(ev.max_overlap_ratio, overlap / P.r[P.index_of(id)]);
  };
  for (const ContactRecord& c : sim.contacts()) {
    update(c.id_i, c.overlap);
    update(c.id_j, c.overlap);
  }
}

double Fragmentation::missing_volume(const Particles& P) const {
  double v = 0.0;
  for (const GrowingChild& g : growing) v += sphere_volume(g.r1) - sphere_volume(P.r[P.index_of(g.id)]);
  return v;
}

std::array<std::int64_t, 4> Fragmentation::counts_by_generation() const {
  std::array<std::int64_t, 4> n{0, 0, 0, 0};
  for (const CrushEvent& e : events) ++n[static_cast<std::size_t>(std::clamp(e.generation, 0, 3))];
  return n;
}

}  // namespace crushbox
