#include "crushbox/core/particles.hpp"

#include <string>

namespace crushbox {

ParticleId Particles::add(const ParticleInit& p) {
  const ParticleId pid = next_id();
  add_with_id(pid, p);
  return pid;
}

namespace {
void check_init(const ParticleInit& p) {
  if (!(p.radius > 0.0)) throw std::invalid_argument("particle radius must be > 0");
  if (!(p.density > 0.0)) throw std::invalid_argument("particle density must be > 0");
  if (!(p.mass_scale >= 1.0)) throw std::invalid_argument("mass_scale must be >= 1");
}
}  // namespace

void Particles::add_with_id(ParticleId pid, const ParticleInit& p) {
  if (pid < 0) throw std::invalid_argument("particle id must be >= 0");
  // slot −1: never used; −2: removed. Ids are never reused, so only −1 is free.
  if (pid < static_cast<ParticleId>(slot_.size()) && slot_[pid] != -1)
    throw std::invalid_argument("particle id " + std::to_string(pid) + " is in use or was used before");
  check_init(p);
  const std::size_t k = id.size();
  for (auto* a : {&id, &parent}) a->emplace_back();
  generation.emplace_back();
  for (auto* a : {&x, &v, &w, &f, &t}) a->emplace_back();
  stress.emplace_back();
  for (auto* a : {&r, &m, &inv_m, &inv_i, &mass_scale}) a->emplace_back();
  fixed.emplace_back();
  set_slot(k, pid, p);
}

ParticleId Particles::replace(ParticleId old, const ParticleInit& p) {
  const std::int64_t k = index_of(old);
  if (k < 0) throw std::invalid_argument("no live particle with id " + std::to_string(old));
  check_init(p);
  const ParticleId pid = next_id();
  slot_[old] = -2;
  set_slot(static_cast<std::size_t>(k), pid, p);
  return pid;
}

void Particles::set_slot(std::size_t k, ParticleId pid, const ParticleInit& p) {
  if (pid >= static_cast<ParticleId>(slot_.size())) slot_.resize(pid + 1, -1);
  slot_[pid] = static_cast<std::int64_t>(k);
  const double mass = p.mass > 0.0 ? p.mass : p.density * sphere_volume(p.radius);
  id[k] = pid;
  parent[k] = p.parent;
  generation[k] = p.generation;
  x[k] = p.position;
  v[k] = p.fixed ? Vec3::Zero() : p.velocity;
  w[k] = p.fixed ? Vec3::Zero() : p.spin;
  f[k] = Vec3::Zero();
  t[k] = Vec3::Zero();
  stress[k] = Sym3{};
  r[k] = p.radius;
  m[k] = mass;
  inv_m[k] = p.fixed ? 0.0 : 1.0 / (p.mass_scale * mass);
  inv_i[k] = p.fixed ? 0.0 : 1.0 / (p.mass_scale * 0.4 * mass * p.radius * p.radius);
  mass_scale[k] = p.mass_scale;
  fixed[k] = p.fixed ? 1 : 0;
}

void Particles::set_radius(std::size_t k, double radius) {
  if (!(radius > 0.0)) throw std::invalid_argument("particle radius must be > 0");
  r[k] = radius;
  if (!fixed[k]) inv_i[k] = 1.0 / (mass_scale[k] * 0.4 * m[k] * radius * radius);
}

template <class T>
static void swap_pop(std::vector<T>& a, std::size_t k) {
  a[k] = a.back();
  a.pop_back();
}

void Particles::remove(ParticleId pid) {
  const std::int64_t k = index_of(pid);
  if (k < 0) throw std::invalid_argument("no live particle with id " + std::to_string(pid));
  const std::size_t last = id.size() - 1;
  const ParticleId moved = id[last];
  swap_pop(id, k); swap_pop(parent, k); swap_pop(generation, k);
  swap_pop(x, k); swap_pop(v, k); swap_pop(w, k); swap_pop(f, k); swap_pop(t, k);
  swap_pop(stress, k); swap_pop(r, k); swap_pop(m, k); swap_pop(inv_m, k); swap_pop(inv_i, k);
  swap_pop(mass_scale, k); swap_pop(fixed, k);
  slot_[pid] = -2;
  if (moved != pid) slot_[moved] = k;
}

template <class T>
static void apply_order(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
  std::vector<T> b(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) b[k] = a[order[k]];
  a.swap(b);
}

void Particles::permute(const std::vector<std::uint32_t>& order) {
  assert(order.size() == size());
  apply_order(id, order); apply_order(parent, order); apply_order(generation, order);
  apply_order(x, order); apply_order(v, order); apply_order(w, order);
  apply_order(f, order); apply_order(t, order); apply_order(stress, order);
  apply_order(r, order); apply_order(m, order); apply_order(inv_m, order);
  apply_order(inv_i, order); apply_order(mass_scale, order); apply_order(fixed, order);
  for (std::size_t k = 0; k < id.size(); ++k) slot_[id[k]] = static_cast<std::int64_t>(k);
}

}  // namespace crushbox
