// Damping and Galilean invariance (docs/shear.md, "Damping while shearing").
//
// A prestressed lattice of touching spheres, periodic on every axis (so it stays compressed)
// with no gravity and no walls, translates at a
// uniform velocity V while its contacts ring. Newton's third law makes every contact force
// (spring, Coulomb slider and dashpot) an internal force, so with contact dashpots alone
// the total momentum must stay M·V to round-off: the dashpot damps the ringing without
// braking the translation. PFC local damping, F_d = −α·|F_k|·sign(v_k), is an external
// force on absolute velocities: it brakes the translating cluster even though the
// cluster as a whole is in equilibrium. That brake is the drag the moving upper half of
// the shear box feels; this test makes it visible on the smallest system that has it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

constexpr double kR = 2.5e-3, kRho = 2650.0;
const Vec3 kV(0.5, 0.0, 0.0);  // translation [m/s]: the default profile's shear velocity

struct Outcome {
  Vec3 p0 = Vec3::Zero(), p1 = Vec3::Zero();  // total momentum before and after [kg·m/s]
  double ke_internal0 = 0, ke_internal1 = 0;  // translational KE relative to the centre of mass [J]
  double mass = 0;                            // [kg]
};

enum class Frame { absolute, moving, layers };

Outcome translate_cluster(double alpha, double beta, int steps, Frame frame = Frame::absolute) {
  one_thread();
  Simulation s;
  s.params.contact.kn = s.params.contact.ks = 5.5e8;  // docs/spec.md §2.1 [N/m]
  s.params.contact.mu = 0.5;
  s.params.contact.mu_roll = 0.1;
  s.params.contact.beta_n = s.params.contact.beta_s = beta;
  s.params.local_damping = alpha;
  if (frame == Frame::moving) {  // both "halves" move with the cluster: the frame of a translating box
    s.params.damping_frame.kind = DampingFrame::Kind::box_halves;
    s.params.damping_frame.v_below = s.params.damping_frame.v_above = kV;
  }
  if (frame == Frame::layers) {  // layers one spacing thick; measured before every step below
    s.params.damping_frame.kind = DampingFrame::Kind::layers;
    s.params.damping_frame.z0 = -0.5 * (1.0 - 1e-5) * 2.0 * kR;
    s.params.damping_frame.dz = (1.0 - 1e-5) * 2.0 * kR;
  }
  s.params.gravity = Vec3::Zero();
  // a 4 x 4 x 4 cubic lattice, spacing (1 − 1e-5)·d: overlap 50 nm, ~27 N per contact, the
  // order of a contact force at 150 kPa; jittered so the contacts ring in every direction
  // (ringing speeds ~mm/s, far below V, as in the box), plus a little random spin
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> jit(-1e-6 * kR, 1e-6 * kR), ws(-1.0, 1.0);
  const double a = (1.0 - 1e-5) * 2.0 * kR;
  s.domain.periodic = {true, true, true};
  s.domain.lo0 = Vec3::Constant(-0.5 * a);
  s.domain.hi0 = Vec3::Constant(3.5 * a);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        ParticleInit p;
        p.radius = kR;
        p.density = kRho;
        p.position = Vec3(i * a + jit(rng), j * a + jit(rng), k * a + jit(rng));
        p.velocity = kV;
        p.spin = Vec3(ws(rng), ws(rng), ws(rng));
        s.particles.add(p);
      }
  s.params.dt = s.stable_time_step(0.2);
  s.init();
  auto measure = [&](Vec3& p, double& ke) {
    const auto& P = s.particles;
    p.setZero();
    double m = 0;
    for (std::size_t q = 0; q < P.size(); ++q) { p += P.m[q] * P.v[q]; m += P.m[q]; }
    const Vec3 vc = p / m;
    ke = 0;
    for (std::size_t q = 0; q < P.size(); ++q) ke += 0.5 * P.m[q] * (P.v[q] - vc).squaredNorm();
    return m;
  };
  Outcome o;
  o.mass = measure(o.p0, o.ke_internal0);
  if (frame == Frame::layers) {
    for (int k = 0; k < steps; ++k) {
      s.params.damping_frame.measure_layers(s.particles);
      s.step();
    }
  } else {
    s.run(steps);
  }
  measure(o.p1, o.ke_internal1);
  return o;
}

constexpr int kSteps = 4000;  // ~40 contact periods

}  // namespace

TEST(Damping, ContactDashpotConservesMomentumOfATranslatingCluster) {
  const Outcome o = translate_cluster(0.0, 0.2, kSteps);
  const Outcome free = translate_cluster(0.0, 0.0, kSteps);
  const double p = o.mass * kV.norm();
  report("|p1 - p0| / (M V), dashpots only", (o.p1 - o.p0).norm() / p, 0.0);
  report("ringing KE with dashpots / without damping", o.ke_internal1 / free.ke_internal1, 0.0);
  // pairwise forces: momentum to round-off (4000 steps x 64 particles x 1e-16)
  EXPECT_LT((o.p1 - o.p0).norm(), 1e-12 * p);
  // ... and the ringing (kinetic energy relative to the centre of mass; it starts at 0,
  // all particles at V, and the overlaps set it ringing) is damped all the same
  EXPECT_GT(free.ke_internal1, 0.0);
  EXPECT_LT(o.ke_internal1, 0.1 * free.ke_internal1);
}

TEST(Damping, LocalDampingBrakesATranslatingCluster) {
  const Outcome o = translate_cluster(0.7, 0.0, kSteps);
  const double p = o.mass * kV.norm();
  const double loss = (o.p0.x() - o.p1.x()) / p;
  report("fraction of the translation momentum lost, local damping 0.7", loss, 0.0);
  // The drag is real and large: the cluster is force-free as a whole, yet it slows.
  EXPECT_GT(loss, 0.05);
  // Without any damping the momentum is conserved (the contact law alone is pairwise).
  const Outcome free = translate_cluster(0.0, 0.0, kSteps);
  EXPECT_LT((free.p1 - free.p0).norm(), 1e-12 * p);
}

// Local damping 0.7 in a frame that moves with the cluster: the sign of v − V flips with
// the ringing, the damping forces average out, and the translation survives while the
// ringing is still damped. Ringing speeds are ~1e-3 of V, so an unbalanced brake of even a
// few per cent of the absolute-frame one would show.
static void expect_translation_survives(Frame frame, const char* name) {
  const Outcome o = translate_cluster(0.7, 0.0, kSteps, frame);
  const Outcome free = translate_cluster(0.0, 0.0, kSteps);
  const double loss = (o.p0.x() - o.p1.x()) / (o.mass * kV.norm());
  report((std::string("fraction of the translation momentum lost, ") + name).c_str(), loss, 0.0);
  report((std::string("ringing KE / no damping, ") + name).c_str(), o.ke_internal1 / free.ke_internal1, 0.0);
  EXPECT_LT(std::abs(loss), 1e-3);
  EXPECT_LT(o.ke_internal1, 0.1 * free.ke_internal1);
}

// The frame told V (what shear.damping_frame = box_halves does for the upper half).
TEST(Damping, LocalDampingInTheMovingFrameDoesNotBrake) { expect_translation_survives(Frame::moving, "moving frame"); }

// The layers frame measures V itself: each layer's mean velocity is the cluster's.
TEST(Damping, LocalDampingInTheLayersFrameDoesNotBrake) { expect_translation_survives(Frame::layers, "layers frame"); }

// measure_layers: mass-weighted mean velocity and inertia-weighted mean spin per layer,
// fixed particles left out, layers up to the highest centre; reference() reads them.
TEST(Damping, LayerMeansAreTheMassAndInertiaWeightedMeans) {
  Particles P;
  auto add = [&](double z, double r, const Vec3& v, const Vec3& w, bool fixed = false) {
    ParticleInit p;
    p.radius = r;
    p.density = kRho;
    p.position = Vec3(0.01, 0.0, z);
    p.velocity = v;
    p.spin = w;
    p.fixed = fixed;
    P.add(p);
  };
  add(0.001, 1e-3, Vec3(1, 0, 0), Vec3(0, 10, 0));             // layer 0
  add(0.004, 2e-3, Vec3(0, 1, 0), Vec3(0, 0, 0));              // layer 0, 8x the mass, 32x the inertia
  add(0.002, 1e-3, Vec3(9, 9, 9), Vec3(9, 9, 9), true);        // layer 0, fixed: left out
  add(0.012, 1e-3, Vec3(0, 0, -2), Vec3(4, 0, 0));             // layer 2; layer 1 empty
  DampingFrame f;
  f.kind = DampingFrame::Kind::layers;
  f.z0 = 0.0;
  f.dz = 0.005;
  f.measure_layers(P);
  ASSERT_EQ(f.v_layer.size(), 3u);
  EXPECT_NEAR((f.v_layer[0] - Vec3(1.0 / 9.0, 8.0 / 9.0, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((f.w_layer[0] - Vec3(0, 10.0 / 33.0, 0)).norm(), 0.0, 1e-14);
  EXPECT_EQ(f.v_layer[1], Vec3::Zero());
  EXPECT_EQ(f.v_layer[2], Vec3(0, 0, -2));
  EXPECT_EQ(f.spin_reference(Vec3(0, 0, 0.013)), Vec3(4, 0, 0));
  EXPECT_EQ(f.reference(Vec3(0, 0, -0.5)), f.v_layer[0]);  // below the floor: layer 0
  EXPECT_EQ(f.reference(Vec3(0, 0, 0.5)), f.v_layer[2]);   // above the top: the last layer
  add(1e9, 1e-3, Vec3(0, 0, 1), Vec3::Zero());                 // thrown out: one top layer, not 2e11
  f.measure_layers(P);
  EXPECT_EQ(f.v_layer.size(), DampingFrame::kMaxLayers);
  EXPECT_EQ(f.reference(Vec3(0, 0, 2e9)), Vec3(0, 0, 1));
  DampingFrame halves;
  halves.kind = DampingFrame::Kind::box_halves;
  halves.z_split = 0.006;
  halves.v_above = Vec3(0.2, 0, 0);
  EXPECT_EQ(halves.reference(Vec3(0, 0, 0.007)), Vec3(0.2, 0, 0));
  EXPECT_EQ(halves.reference(Vec3(0, 0, 0.005)), Vec3::Zero());
  EXPECT_EQ(halves.spin_reference(Vec3(0, 0, 0.007)), Vec3::Zero());
}

// The work local damping does is reported per step (series `damping_work`, docs/hdf5.md)
// so that a shear run can show how much of the walls' work damping takes. A particle in
// free fall has F = m·g and F_d = −α·m·|g| against its motion, so once it falls the
// damping work is exactly −α times the work of gravity, and with the step's mid
// velocities the leapfrog's kinetic energy balance ΔKE = W_gravity + W_damping is exact.
// Spheres falling in a 2 m box under gravity, with local damping α and no contacts yet.
static void falling_box(Simulation& s, double alpha) {
  one_thread();
  s.params.contact.kn = s.params.contact.ks = 5.5e8;
  s.params.local_damping = alpha;
  s.params.gravity = Vec3(0.0, 0.0, -9.81);
  s.domain.lo0 = Vec3::Constant(-1.0);
  s.domain.hi0 = Vec3::Constant(1.0);
}
static ParticleInit sphere() {
  ParticleInit p;
  p.radius = kR;
  p.density = kRho;
  return p;
}

TEST(Damping, DampingWorkClosesTheEnergyBalanceOfAFallingSphere) {
  Simulation s;
  const double alpha = 0.3;
  falling_box(s, alpha);
  ParticleInit p = sphere();
  p.velocity = Vec3(0.0, 0.0, 0.2);  // thrown up: damping opposes gravity first, then aids it
  s.particles.add(p);
  s.params.dt = 1e-4;
  s.init();
  const double m = s.particles.m[0];
  auto ke = [&] { return 0.5 * m * s.particles.v[0].squaredNorm(); };
  double w_g_up = 0, w_d_up = 0, w_g_down = 0, w_d_down = 0;
  const double ke0 = ke();
  for (int k = 0; k < 2000; ++k) {
    const Vec3 v0 = s.particles.v[0];
    s.step();
    const Vec3 vm = 0.5 * (v0 + s.particles.v[0]);
    const double wg = s.params.dt * m * s.params.gravity.dot(vm);
    // sort by the direction of motion at the step's start (the sign local damping sees)
    (v0.z() > 0 ? w_g_up : w_g_down) += wg;
    (v0.z() > 0 ? w_d_up : w_d_down) += s.last_damping_work();
  }
  const double w_g = w_g_up + w_g_down, w_d = w_d_up + w_d_down;
  report("(KE1 - KE0 - W_g - W_d) / W_g", (ke() - ke0 - w_g - w_d) / w_g, 0.0);
  report("W_d / W_g while falling", w_d_down / w_g_down, -alpha);
  EXPECT_NEAR(ke() - ke0, w_g + w_d, 1e-12 * std::abs(w_g));
  EXPECT_GT(w_g_down, 0.0);
  // steps that start falling: sign(v) is fixed, so the ratio is −α to round-off (the step
  // that turns round starts rising and is in the other sum)
  EXPECT_NEAR(w_d_down / w_g_down, -alpha, 1e-12);
  EXPECT_LT(w_d_up, 0.0);  // rising: damping takes energy as well
  EXPECT_LT(w_d, 0.0);
}

// The damping zone (shear.crush_damping): the seeds (by id) and the particles listed as
// their neighbours are damped with the zone's α, every other particle with the bulk α.
// Three spheres fall freely: a seed, a sphere 0.2 mm from it (inside the skin, so listed,
// not touching) and one 50 mm away. While falling, F_d = α·m·g against the motion, so the
// velocity gained is (1 − α)·g·t: 0.7 of the free fall's in the zone, 1 outside.
TEST(Damping, TheZoneDampsItsSeedAndListedNeighboursOnly) {
  Simulation s;
  falling_box(s, 0.0);
  s.params.zone_damping = 0.3;
  ParticleInit p = sphere();
  const ParticleId seed = s.particles.add(p);
  p.position = Vec3(2.0 * kR + 2e-4, 0.0, 0.0);
  s.particles.add(p);
  p.position = Vec3(0.05, 0.0, 0.0);
  s.particles.add(p);
  s.params.zone_seeds = {seed};
  s.params.dt = 1e-4;
  s.init();
  // slots may be reordered by a rebuild: the spheres are followed by id (0 seed, 1, 2)
  auto vz = [&](ParticleId id) { return s.particles.v[static_cast<std::size_t>(s.particles.index_of(id))].z(); };
  s.step();  // from rest: sign(v) = 0, no damping anywhere
  const double v1[3] = {vz(0), vz(1), vz(2)};
  const int n = 500;
  double w_d = 0.0;
  for (int k = 0; k < n; ++k) {
    s.step();
    w_d += s.last_damping_work();
  }
  const double free_gain = -9.81 * s.params.dt * n;
  const double seed_gain = (vz(0) - v1[0]) / free_gain, near_gain = (vz(1) - v1[1]) / free_gain,
               far_gain = (vz(2) - v1[2]) / free_gain;
  report("seed: gain / free fall", seed_gain, 0.7);
  report("listed neighbour: gain / free fall", near_gain, 0.7);
  report("far sphere: gain / free fall", far_gain, 1.0);
  EXPECT_NEAR(seed_gain, 0.7, 1e-12);
  EXPECT_NEAR(near_gain, 0.7, 1e-12);
  EXPECT_NEAR(far_gain, 1.0, 1e-12);
  EXPECT_LT(w_d, 0.0);
  // an empty zone: bulk α everywhere, so no damping at all here
  s.params.zone_seeds.clear();
  const double vc = vz(0);
  s.step();
  EXPECT_NEAR(vz(0) - vc, -9.81 * s.params.dt, 1e-15);
  EXPECT_EQ(s.last_damping_work(), 0.0);
}
