#include "crushbox/core/integrator.hpp"

#include <cmath>

namespace crushbox {

namespace {
inline int sign_component(double x) { return (x > 0.0) - (x < 0.0); }
}  // namespace

void Integrator::step(Particles& P, std::vector<Wall>& walls, double dt, const Vec3& gravity, double alpha_bulk,
                      const DampingFrame& frame_in, bool parallel, const std::vector<std::uint8_t>& zone,
                      double zone_alpha) {
  const std::size_t n = P.size();
  const Vec3 g = gravity;
  const DampingFrame& frame = frame_in;
  const bool has_zone = zone.size() == n;  // Simulation::mark_zone leaves it empty when there is none
  damping_w_.assign(alpha_bulk > 0.0 || (has_zone && zone_alpha > 0.0) ? n : 0, 0.0);
#pragma omp parallel for schedule(static) if (parallel)
  for (std::size_t i = 0; i < n; ++i) {
    if (P.fixed[i]) continue;
    Vec3 f = P.f[i] + P.m[i] * g;  // gravity on the physical mass
    Vec3 t = P.t[i];
    const double alpha = has_zone && zone[i] ? zone_alpha : alpha_bulk;
    if (alpha > 0.0) {
      // PFC local damping: F_d = −α·|F_k|·sign(v_k − v_ref,k), per component, v_ref and
      // ω_ref of the damping frame (zero unless it is box_halves or layers)
      const Vec3 vr = P.v[i] - frame.reference(P.x[i]);
      const Vec3 wr = P.w[i] - frame.spin_reference(P.x[i]);
      Vec3 fd, td;
      for (int a = 0; a < 3; ++a) {
        fd[a] = -alpha * std::abs(f[a]) * sign_component(vr[a]);
        td[a] = -alpha * std::abs(t[a]) * sign_component(wr[a]);
      }
      f += fd;
      t += td;
      const Vec3 v0 = P.v[i], w0 = P.w[i];
      P.v[i] += (dt * P.inv_m[i]) * f;
      P.w[i] += (dt * P.inv_i[i]) * t;
      damping_w_[i] = 0.5 * dt * (fd.dot(v0 + P.v[i]) + td.dot(w0 + P.w[i]));
    } else {
      P.v[i] += (dt * P.inv_m[i]) * f;
      P.w[i] += (dt * P.inv_i[i]) * t;
    }
    P.x[i] += dt * P.v[i];
  }
  double w = 0.0;
  for (double wi : damping_w_) w += wi;
  damping_work_ = w;
  for (Wall& wl : walls) wl.centre += dt * wl.velocity;
}

void DampingFrame::measure_layers(const Particles& P) {
  const std::size_t n = P.size();
  double zmax = z0;
  for (std::size_t i = 0; i < n; ++i) zmax = std::max(zmax, P.x[i].z());
  // a grain thrown far out must not allocate a layer per dz up to it: the top layer takes it
  const auto count = static_cast<std::size_t>(std::min(std::floor((zmax - z0) / dz), static_cast<double>(kMaxLayers - 1))) + 1;
  v_layer.assign(count, Vec3::Zero());
  w_layer.assign(count, Vec3::Zero());
  std::vector<double> m(count, 0.0), inertia(count, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (P.fixed[i]) continue;
    const std::size_t k = layer_of(P.x[i].z());
    const double I = 0.4 * P.m[i] * P.r[i] * P.r[i];  // physical, not the scaled inertia
    v_layer[k] += P.m[i] * P.v[i];
    w_layer[k] += I * P.w[i];
    m[k] += P.m[i];
    inertia[k] += I;
  }
  for (std::size_t k = 0; k < count; ++k) {
    if (m[k] > 0.0) v_layer[k] /= m[k];
    if (inertia[k] > 0.0) w_layer[k] /= inertia[k];
  }
}

}  // namespace crushbox
