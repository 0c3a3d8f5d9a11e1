#include "crushbox/core/wall_contacts.hpp"

#include <algorithm>
#include <cmath>

namespace crushbox {

void WallContacts::set_walls(const std::vector<Wall>& walls, const ContactParams& contact) {
  wall_params_.clear();
  for (const Wall& w : walls) {
    ContactParams p = contact;
    p.mu = w.friction;
    p.mu_roll = w.rolling_friction;
    p.rolling = contact.rolling && w.rolling_friction > 0.0;
    wall_params_.push_back(p);
  }
}

void WallContacts::reset(const NeighbourList& list, const std::vector<ParticleId>& id, const ContactArchive& archive) {
  const std::vector<std::uint16_t>& wall = list.wall_index();
  const std::size_t nc = wall.size();
  hist_.assign(nc, ContactHistory{});
  touch_.assign(nc, 0);
  result_.resize(nc);
  for (std::size_t k = 0; k < list.wall_slots(); ++k)
    for (std::uint32_t c = list.wall_begin(k); c < list.wall_begin(k + 1); ++c)
      if (const HistoryEntry* e = archive.find(id[k], -1 - ParticleId(wall[c]))) hist_[c] = e->h;
}

void WallContacts::patched(const NeighbourList& list, const NeighbourList::Patch& patch) {
  for (std::uint32_t k : patch.slots)
    for (std::uint32_t c = list.wall_begin(k); c < list.wall_begin(k + 1); ++c) hist_[c] = ContactHistory{};
  const std::size_t nc = list.wall_index().size();
  hist_.resize(nc, ContactHistory{});
  touch_.resize(nc, 0);
  result_.resize(nc);
}

void WallContacts::add(std::size_t i, const Particles& P, const std::vector<Wall>& walls, const NeighbourList& list,
                       double dt, Vec3& f, Vec3& t, Sym3& s) {
  const Vec3 xi = P.x[i], vi = P.v[i], wi = P.w[i];
  const double ri = P.r[i];
  const std::uint16_t* wall = list.wall_index().data();
  for (std::uint32_t c = list.wall_begin(i); c < list.wall_begin(i + 1); ++c) {
    const Wall& wl = walls[wall[c]];
    const Vec3 d = wl.closest_point(xi) - xi;
    const double d2 = d.squaredNorm();
    if (d2 >= ri * ri) {
      touch_[c] = 0;
      hist_[c] = ContactHistory{};
      continue;
    }
    const double dist = std::sqrt(d2);
    ContactKinematics k;
    k.n = dist > 0.0 ? Vec3(d / dist) : Vec3(-wl.normal);
    k.overlap = ri - dist;
    const double ai = ri - 0.5 * k.overlap;
    const Vec3 nv = k.n;
    k.v_rel = Vec3(wl.velocity - (vi + wi.cross(ai * nv)));
    k.w_rel = Vec3(-wi);
    k.m_eff = P.mass_scale[i] * P.m[i];
    k.r_eff = ri;
    const ContactResult res = evaluate_contact(wall_params_[wall[c]], k, dt, hist_[c]);
    const Vec3 fw = res.force;
    f += fw;
    t += ai * nv.cross(fw) + Vec3(res.moment);
    s.add_sym_outer(nv, fw, ai);
    touch_[c] = 1;
    result_[c] = Result{fw, res.moment, nv, xi + ai * nv, ai};
  }
}

void WallContacts::sum_loads(std::vector<Wall>& walls, const NeighbourList& list) const {
  for (Wall& wl : walls) { wl.force.setZero(); wl.moment.setZero(); wl.contacts = 0; }
  const std::vector<std::uint16_t>& wall = list.wall_index();
  for (std::size_t c = 0; c < wall.size(); ++c) {
    if (!touch_[c]) continue;
    Wall& wl = walls[wall[c]];
    const Result& r = result_[c];
    ++wl.contacts;
    wl.force -= r.force;
    wl.moment += (r.point - wl.centre).cross(-r.force) - r.moment;
  }
}

void WallContacts::collect_history(const NeighbourList& list, const std::vector<ParticleId>& id,
                                   std::vector<HistoryEntry>& out) const {
  const std::size_t n = std::min(id.size(), list.wall_slots());
  for (std::size_t i = 0; i < n; ++i)
    for (std::uint32_t c = list.wall_begin(i); c < list.wall_begin(i + 1); ++c)
      if (!list.renewed(i) && !is_zero(hist_[c])) out.push_back({id[i], -1 - ParticleId(list.wall_index()[c]), hist_[c]});
}

}  // namespace crushbox
