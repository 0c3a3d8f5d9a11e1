// Determinism across thread counts: the engine promises the same bytes on any number of
// threads (every pair force in its own slot, per-particle sums in list order, no atomics).
// Expectation: positions, velocities, spins, forces, torques, stresses, the particle
// order, wall loads and contact records bitwise identical (memcmp / ==) between 1, 2 and 3
// OpenMP threads. Tolerance: none (exact).
#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

struct State {
  std::vector<ParticleId> id;
  std::vector<Vec3> x, v, w, f, t;
  std::vector<Sym3> stress;
  std::vector<Vec3> wall_force, wall_moment;
  std::vector<double> contact_data;  // flattened contact records
  std::int64_t rebuilds = 0;
};

State capture(const Simulation& s) {
  State st;
  st.id = s.particles.id;
  st.x = s.particles.x; st.v = s.particles.v; st.w = s.particles.w;
  st.f = s.particles.f; st.t = s.particles.t; st.stress = s.particles.stress;
  for (const Wall& w : s.walls) { st.wall_force.push_back(w.force); st.wall_moment.push_back(w.moment); }
  for (const ContactRecord& c : s.contacts()) {
    const double row[] = {double(c.id_i), double(c.id_j), double(c.wall), c.point.x(), c.point.y(),
                          c.point.z(), c.normal.x(), c.normal.y(), c.normal.z(), c.fn, c.ft.x(),
                          c.ft.y(), c.ft.z(), c.moment.x(), c.moment.y(), c.moment.z(), c.overlap};
    st.contact_data.insert(st.contact_data.end(), std::begin(row), std::end(row));
  }
  st.rebuilds = s.rebuild_count();
  return st;
}

void expect_identical(const State& a, const State& b, int threads) {
  EXPECT_TRUE(same_bytes(a.id, b.id)) << threads << " threads: particle order";
  EXPECT_TRUE(same_bytes(a.x, b.x)) << threads << " threads: positions";
  EXPECT_TRUE(same_bytes(a.v, b.v)) << threads << " threads: velocities";
  EXPECT_TRUE(same_bytes(a.w, b.w)) << threads << " threads: spins";
  EXPECT_TRUE(same_bytes(a.f, b.f)) << threads << " threads: forces";
  EXPECT_TRUE(same_bytes(a.t, b.t)) << threads << " threads: torques";
  EXPECT_TRUE(same_bytes(a.stress, b.stress)) << threads << " threads: stresses";
  EXPECT_TRUE(same_bytes(a.wall_force, b.wall_force)) << threads << " threads: wall forces";
  EXPECT_TRUE(same_bytes(a.wall_moment, b.wall_moment)) << threads << " threads: wall moments";
  EXPECT_TRUE(same_bytes(a.contact_data, b.contact_data)) << threads << " threads: contacts";
  EXPECT_EQ(a.rebuilds, b.rebuilds);
}

// 14 × 14 × 13 = 2548 spheres, R = 2.5 mm·(1 + ε), ε uniform in [0, 4e-5], on a simple
// cubic lattice of spacing 5 mm jittered by ±20 nm: every sphere presses on its six
// neighbours (or the walls) with overlaps up to 2e-7 m (forces up to ~100 N, as in a
// loaded specimen), in a closed box of six walls (the top one moving down), gravity,
// μ = 0.5, μr = 0.1 on particles and walls, random velocities (0.02 m/s) and spins
// (surface speed ~0.25 m/s) so shear and rolling springs load, normal and shear dashpots,
// PFC local damping 0.7, and a skin small enough (50 nm) that the list is rebuilt and the
// particles re-sorted many times in 300 steps.
void build_box(Simulation& s) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> ue(0.0, 4e-5), uj(-2e-8, 2e-8);
  std::normal_distribution<double> nv(0.0, 0.02), nw(0.0, 100.0);
  const int nx = 14, ny = 14, nz = 13;
  const double h = 5e-3;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        ParticleInit p;
        p.radius = 2.5e-3 * (1.0 + ue(rng));
        p.position = Vec3((i + 0.5) * h + uj(rng), (j + 0.5) * h + uj(rng), (k + 0.5) * h + uj(rng));
        p.velocity = Vec3(nv(rng), nv(rng), nv(rng));
        p.spin = Vec3(nw(rng), nw(rng), nw(rng));
        s.particles.add(p);
      }
  const Vec3 hi(nx * h, ny * h, nz * h);
  const double big = 1.0;
  auto wall = [&](const char* name, const Vec3& c, const Vec3& n) {
    Wall w = make_wall(name, c, n, Vec3::UnitX(), big, big);
    w.friction = 0.5;
    w.rolling_friction = 0.1;
    s.walls.push_back(w);
  };
  wall("bottom", Vec3(hi.x() / 2, hi.y() / 2, 0), Vec3::UnitZ());
  wall("top", Vec3(hi.x() / 2, hi.y() / 2, hi.z()), -Vec3::UnitZ());
  wall("x0", Vec3(0, hi.y() / 2, hi.z() / 2), Vec3::UnitX());
  wall("x1", Vec3(hi.x(), hi.y() / 2, hi.z() / 2), -Vec3::UnitX());
  wall("y0", Vec3(hi.x() / 2, 0, hi.z() / 2), Vec3::UnitY());
  wall("y1", Vec3(hi.x() / 2, hi.y(), hi.z() / 2), -Vec3::UnitY());
  s.walls[1].velocity = Vec3(0, 0, -0.05);
  s.params.gravity = Vec3(0, 0, -9.81);
  s.params.contact.mu = 0.5;
  s.params.contact.mu_roll = 0.1;
  s.params.contact.beta_n = 0.1;
  s.params.contact.beta_s = 0.1;
  s.params.local_damping = 0.7;
  s.params.dt = s.stable_time_step(0.1);
  s.params.skin = 5e-8;
}

// Periodic on all axes with a constant-volume pure-shear deformation (x compressed,
// y extended): exercises wrapping, image velocities and the box-change rebuild criterion.
void build_periodic(Simulation& s) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> ur(1.5e-3, 2.5e-3), u01(0.0, 1.0);
  std::normal_distribution<double> nv(0.0, 0.5);
  const int n = 2000;
  std::vector<double> r(n);
  double vol = 0;
  for (double& x : r) { x = ur(rng); vol += sphere_volume(x); }
  const double L = std::cbrt(vol / 0.55);  // dense: many overlaps
  for (int k = 0; k < n; ++k) {
    ParticleInit p;
    p.radius = r[k];
    p.position = Vec3(u01(rng), u01(rng), u01(rng)) * L;
    p.velocity = Vec3(nv(rng), nv(rng), nv(rng));
    s.particles.add(p);
  }
  s.domain.periodic = {true, true, true};
  s.domain.lo0 = Vec3::Zero();
  s.domain.hi0 = Vec3::Constant(L);
  s.domain.shear.on = true;
  s.domain.shear.compress_axis = 0;
  s.domain.shear.extend_axis = 1;
  s.domain.shear.rate = 20.0;
  // soft springs so that the random deep overlaps do not explode (particles would then
  // move by a good fraction of the overlap per step and force a rebuild at every step)
  s.params.contact.kn = s.params.contact.ks = 10.0;
  s.params.contact.mu = 0.5;
  s.params.contact.mu_roll = 0.1;
  s.params.contact.beta_n = 0.2;
  s.params.local_damping = 0.0;
  s.params.dt = 1e-6;
  s.params.skin = 1e-4;
}

State run_with_threads(void (*build)(Simulation&), int threads, int steps) {
  omp_set_num_threads(threads);
  Simulation s;
  build(s);
  s.params.min_parallel_particles = 0;  // threaded loops whatever the size
  s.init();
  const auto t0 = std::chrono::steady_clock::now();
  s.run(steps - 1);
  step_recording(s);  // the last step keeps contact records for the comparison
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[timing] %zu particles x %d steps on %d thread(s): %.3f s (%.2f M particle-steps/s)\n",
              s.particles.size(), steps, threads, sec, s.particles.size() * steps / sec * 1e-6);
  return capture(s);
}

}  // namespace

TEST(Determinism, ClosedBoxWithGravityOneTwoThreeThreads) {
  const int steps = 300;
  const State a = run_with_threads(build_box, 1, steps);
  ASSERT_GT(a.rebuilds, 3) << "the test must cover re-sorting rebuilds";
  ASSERT_LT(a.rebuilds, 150);
  ASSERT_GT(a.contact_data.size(), 17u * 5000u) << "dense: thousands of contacts";
  for (int th : {2, 3}) expect_identical(a, run_with_threads(build_box, th, steps), th);
  report("determinism box: rebuilds in 300 steps", static_cast<double>(a.rebuilds), 0.0);
  report("determinism box: contacts", static_cast<double>(a.contact_data.size() / 17), 0.0);
}

TEST(Determinism, PeriodicPureShearOneTwoThreads) {
  const int steps = 300;
  const State a = run_with_threads(build_periodic, 1, steps);
  ASSERT_GT(a.rebuilds, 3);
  ASSERT_LT(a.rebuilds, 150);
  expect_identical(a, run_with_threads(build_periodic, 2, steps), 2);
  report("determinism periodic: rebuilds in 300 steps", static_cast<double>(a.rebuilds), 0.0);
  report("determinism periodic: contacts", static_cast<double>(a.contact_data.size() / 17), 0.0);
}
