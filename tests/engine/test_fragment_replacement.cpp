// Crushing in a running simulation (core/fragment_replacement.*): a sphere crushed between two
// platens at the force its drawn strength predicts, conservation through the crush,
// ids, ordering of simultaneous crushes, growing children protected, history dropped.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "crushbox/core/fragment_replacement.hpp"
#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

constexpr double kR = 2.5e-3;     // 5 mm sphere [m]
constexpr double kRho = 2650.0;   // [kg/m³]
constexpr double kKn = 5.5e8;     // [N/m]

SimulationParams params() {
  SimulationParams p;
  p.contact.kn = p.contact.ks = kKn;
  p.contact.mu = 0.5;
  p.contact.mu_roll = 0.1;
  p.local_damping = 0.7;
  return p;
}

CrushParams crush_params() {
  CrushParams c;
  c.strength.q0 = 5.5e6;
  c.seed = 11;
  c.growth_steps = 2000;
  return c;
}

// Octahedral shear stress of a sphere of radius R [m] loaded by two opposite forces F [N]
// at lever arms a [m]: σ_zz = −2aF/V, q = (√2/3)|σ_zz| (= (2√2/π)·F/d² for a = R).
double q_two_forces(double F, double R, double a) { return std::sqrt(2.0) / 3.0 * 2.0 * a * F / sphere_volume(R); }

}  // namespace

TEST(FragmentReplacement, TwoForceFormulaMatchesThePaperForm) {
  const double F = 100.0, d = 2 * kR;
  EXPECT_NEAR(q_two_forces(F, kR, kR), 2.0 * std::sqrt(2.0) / kPi * F / (d * d), 1e-9);
}

// A sphere between a fixed bottom platen and a top platen moving down crushes in the step
// after the one whose stress first reaches its drawn strength; the platen force then is
// the criterion's force to within the force increment of one step. The children then come
// to rest inside the gap, and mass, momentum and (once grown) volume are conserved.
TEST(FragmentReplacement, SphereBetweenPlatensCrushesAtThePredictedForce) {
  one_thread();
  Simulation sim;
  sim.params = params();
  ParticleInit pi;
  pi.radius = kR;
  pi.density = kRho;
  const ParticleId pid = sim.particles.add(pi);
  // Rough platens and gravity: the children must settle on the bottom platen.
  sim.params.gravity = Vec3(0, 0, -9.81);
  sim.walls.push_back(plane(Vec3(0, 0, -kR), Vec3(0, 0, 1), 0.5, 0.1));
  sim.walls.push_back(plane(Vec3(0, 0, kR), Vec3(0, 0, -1), 0.5, 0.1));
  const double v_platen = 0.002;  // [m/s]
  sim.walls[1].velocity = Vec3(0, 0, -v_platen);
  sim.params.dt = sim.stable_time_step(0.3);
  sim.init();

  Fragmentation frag;
  frag.params = crush_params();
  frag.params.growth_steps = 200000;  // 15 ms: the children part at ~3 cm/s
  frag.params.growth_stress_limit = 1e6;  // [Pa] a child pauses while loaded above 1 MPa
  frag.init(sim.particles);
  const double q_lim = frag.strength(pid);
  EXPECT_EQ(q_lim, particle_strength(frag.params.strength, frag.params.seed, pid, 2 * kR));
  const double m0 = sim.particles.m[0];

  // Force increment per step: the gap closes by v·dt, shared by two springs in series.
  const double dF_step = kKn * v_platen * sim.params.dt / 2.0;
  // q of the sphere from the two platen forces, with the engine's lever arms R − δ/2:
  // σ_zz = −(a_t·F_t + a_b·F_b)/V (the two forces differ slightly while the sphere moves).
  auto q_platens = [&]() {
    const double ft = sim.walls[1].force.z(), fb = -sim.walls[0].force.z();
    const double at = kR - 0.5 * ft / kKn, ab = kR - 0.5 * fb / kKn;
    return std::sqrt(2.0) / 3.0 * (at * ft + ab * fb) / sphere_volume(kR);
  };
  double f_prev = 0.0, f_last = 0.0, f_bottom = 0.0, q_prev = 0.0, q_last = 0.0;
  Vec3 momentum_before = Vec3::Zero();
  std::int64_t steps = 0;
  while (frag.events.empty() && steps < 200000) {
    momentum_before = m0 * sim.particles.v[0];
    frag.crush_and_grow(sim, 0.0);
    if (!frag.events.empty()) break;
    sim.step();
    f_prev = f_last;
    f_last = sim.walls[1].force.z();
    q_prev = q_last;
    q_last = q_platens();
    f_bottom = -sim.walls[0].force.z();
    ++steps;
  }
  ASSERT_EQ(frag.events.size(), 1u);
  const CrushEvent ev = frag.events[0];
  // The deciding step is the first whose stress (from the platen forces) reaches q_lim,
  // and the platen force then is the criterion's force F* to within one step's increment.
  report("q from the platen forces at crush [Pa]", q_last, q_lim);
  EXPECT_GE(q_last, q_lim * (1 - 1e-9));
  EXPECT_LT(q_prev, q_lim * (1 + 1e-9));
  // Force: the mean of the two platen forces (they differ by the sphere's inertia).
  const double f_mean = 0.5 * (f_last + f_bottom);
  const double a = kR - 0.5 * f_mean / kKn;  // lever arm R − δ/2 of the engine's stress [m]
  const double F_star = q_lim / q_two_forces(1.0, kR, a);
  report("mean platen force at crush [N]", f_mean, F_star);
  EXPECT_LE(std::abs(f_mean - F_star), 2.0 * dF_step) << "dF per step " << dF_step << ", previous step " << f_prev;
  EXPECT_GE(ev.q, ev.q_lim);
  EXPECT_EQ(ev.parent, pid);
  EXPECT_EQ(ev.generation, 0);

  // ids: the parent is retired, the children are new ids in vertex order.
  EXPECT_EQ(sim.particles.index_of(pid), -1);
  EXPECT_EQ(sim.particles.size(), 4u);
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(ev.children[c], pid + 1 + c);
    const std::int64_t k = sim.particles.index_of(ev.children[c]);
    ASSERT_GE(k, 0);
    EXPECT_EQ(sim.particles.parent[k], pid);
    EXPECT_EQ(sim.particles.generation[k], 1);
    EXPECT_EQ(sim.particles.mass_scale[k], 4.0);  // inertial mass of the parent
  }
  // Mass exactly, momentum to rounding (the parent had v, ω ≈ 0 · …).
  double m = 0.0;
  Vec3 p = Vec3::Zero();
  for (std::size_t k = 0; k < 4; ++k) {
    m += sim.particles.m[k];
    p += sim.particles.m[k] * sim.particles.v[k];
  }
  EXPECT_EQ(m, m0);
  EXPECT_LE((p - momentum_before).norm(), 1e-15 * (momentum_before.norm() + m0 * 1e-3));

  // Unload as a load frame would: the top platen backs off 2 mm at 50 mm/s, then stops;
  // the children grow and settle under gravity. (Grown, 3.15 mm, they stack 5.72 mm high
  // as a tetrahedron and 6.3 mm as a column: more than the 5 mm gap, which would jam
  // them between fixed platens; the pause keeps them from being driven into the platens
  // while the gap opens.)
  const std::int64_t retreat = std::llround(2e-3 / (0.05 * sim.params.dt));
  sim.walls[1].velocity = Vec3(0, 0, 0.05);
  for (std::int64_t s = 0; s < frag.params.growth_steps + 2000000; ++s) {
    if (s == retreat) sim.walls[1].velocity.setZero();
    frag.crush_and_grow(sim, 0.0);
    sim.step();
  }
  const CrushEvent grown = frag.events[0];
  EXPECT_TRUE(frag.growing.empty());
  EXPECT_EQ(frag.events.size(), 1u) << "children re-crushed";
  double vol = 0.0;
  const double bottom = sim.walls[0].centre.z(), top = sim.walls[1].centre.z();
  for (std::size_t k = 0; k < sim.particles.size(); ++k) {
    const double r = sim.particles.r[k], z = sim.particles.x[k].z();
    vol += sphere_volume(r);
    EXPECT_GT(z - r, bottom - 0.01 * r) << "child below the bottom platen";
    EXPECT_LT(z + r, top + 0.01 * r) << "child above the top platen";
  }
  EXPECT_NEAR(vol / sphere_volume(kR), 1.0, 1e-12);
  const double ke = sim.kinetic_energy();
  report("children kinetic energy after settling [J]", ke, 0.0);
  // At rest: against the elastic energy released by the crush, 2·F*²/(2·kn) ≈ 1.3e-5 J.
  const double released = F_star * F_star / kKn;
  EXPECT_LT(ke, 1e-2 * released);  // measured 5.3e-8 J: the last children still roll slowly
  std::printf("[measured] growth work %.3e J, kinetic energy injected %.3e J\n", grown.growth_work,
              grown.ke_injected);
}

// Several parents in one step: replaced in increasing id order whatever the storage
// order, children numbered in that order; growing children and d ≤ d_lim are not crushed;
// the parent's contact history is gone after the rebuild.
TEST(FragmentReplacement, SimultaneousCrushesAreOrderedByIdAndChildrenProtected) {
  one_thread();
  Simulation sim;
  sim.params = params();
  ParticleInit pi;
  pi.density = kRho;
  pi.radius = kR;
  for (int k = 0; k < 4; ++k) {
    pi.position = Vec3(0.02 * k, 0, 0);
    sim.particles.add(pi);
  }
  pi.radius = 0.4e-3;  // 0.8 mm: below d_lim = 1 mm
  pi.position = Vec3(0.1, 0, 0);
  const ParticleId small = sim.particles.add(pi);
  // A pair in contact (ids 0 and 1 touching) so that history exists.
  sim.particles.x[1] = Vec3(2 * kR - 1e-9, 0, 0);  // 0.55 N: q ~ 10 kPa, far below any strength
  sim.particles.v[1] = Vec3(0.01, 0.0, 0.0);
  sim.params.dt = sim.stable_time_step(0.3);
  sim.init();
  for (int s = 0; s < 3; ++s) sim.step();
  ContactHistory h;
  ASSERT_TRUE(sim.pair_history(0, 1, h));
  // Reverse the storage order: the outcome must not depend on it.
  std::vector<std::uint32_t> order(sim.particles.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(order.size() - 1 - k);
  sim.particles.permute(order);
  sim.begin_particle_change();

  Fragmentation frag;
  frag.params = crush_params();
  frag.init(sim.particles);
  auto load = [&](ParticleId id, double q) {  // a pure shear stress of octahedral value q
    Sym3 s{};
    s.xy = q / std::sqrt(2.0 / 3.0);  // 9q² = 6σxy² → σxy = √(3/2)·q
    sim.particles.stress[sim.particles.index_of(id)] = s;
  };
  for (ParticleId id : {ParticleId(3), ParticleId(0), small}) load(id, 1e9);
  EXPECT_EQ(frag.crush_and_grow(sim, 1.0e-3), 2);
  ASSERT_EQ(frag.events.size(), 2u);
  EXPECT_EQ(frag.events[0].parent, 0);
  EXPECT_EQ(frag.events[1].parent, 3);
  EXPECT_EQ(frag.events[0].displacement, 1.0e-3);
  const ParticleId first_child = small + 1;
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(frag.events[0].children[c], first_child + c);
    EXPECT_EQ(frag.events[1].children[c], first_child + 4 + c);
  }
  EXPECT_GE(sim.particles.index_of(small), 0) << "a particle at d <= d_lim crushed";
  // Growing children are protected even when overloaded.
  for (ParticleId c : frag.events[0].children) load(c, 1e9);
  EXPECT_EQ(frag.crush_and_grow(sim, 0.0), 0);
  sim.step();
  for (const auto& e : sim.history()) {
    EXPECT_NE(e.a, 0);
    EXPECT_NE(e.b, 0);
  }
  // A second crush of a fresh particle takes the next ids: none is ever reused.
  load(2, 1e9);
  EXPECT_EQ(frag.crush_and_grow(sim, 0.0), 1);
  EXPECT_EQ(frag.events[2].children[0], first_child + 8);
  EXPECT_EQ(frag.counts_by_generation()[0], 3);
}

// Without inertial-mass scaling the children carry their physical mass.
TEST(FragmentReplacement, InertialMassScalingSwitch) {
  one_thread();
  for (bool scaling : {true, false}) {
    Simulation sim;
    sim.params = params();
    ParticleInit pi;
    pi.density = kRho;
    pi.radius = kR;
    sim.particles.add(pi);
    sim.params.dt = 1e-8;
    sim.init();
    Fragmentation frag;
    frag.params = crush_params();
    frag.params.inertial_mass_scaling = scaling;
    frag.init(sim.particles);
    Sym3 s{};
    s.xy = 1e9;
    sim.particles.stress[0] = s;
    ASSERT_EQ(frag.crush_and_grow(sim, 0.0), 1);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(sim.particles.mass_scale[k], scaling ? 4.0 : 1.0);
      EXPECT_DOUBLE_EQ(1.0 / sim.particles.inv_m[k], sim.particles.m[k] * (scaling ? 4.0 : 1.0));
    }
  }
}
