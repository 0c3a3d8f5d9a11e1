// Particle average stress (docs/spec.md §2.2): σ = (1/V_p)·Σ_c sym((x_c − x_p) ⊗ F_c), F_c the
// force on the particle at contact c, x_c the middle of the overlap, V_p = 4/3 π R³.
// Hand computations for static configurations, evaluated by one step (forces at the
// initial positions). Tolerance: 1e-13 relative — the engine computes the same products
// in possibly another order (pure round-off).
#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

constexpr double kR = 2.5e-3;

void expect_sym_near(const Mat3& got, const Mat3& want, double tol, const char* what) {
  const double scale = want.cwiseAbs().maxCoeff();
  EXPECT_LT((got - want).cwiseAbs().maxCoeff(), tol * scale) << what << "\ngot\n" << got << "\nwant\n" << want;
  report(what, (got - want).cwiseAbs().maxCoeff() / scale, 0.0);
}

}  // namespace

// One sphere squeezed between the plane z = 0 (normal +z) and the plane z = H (normal
// −z), overlap δ on each side, so F = kn·δ. Contact points at the middle of the overlaps:
// x_c − x_p = ∓(R − δ/2)·ẑ, forces ±F·ẑ. Hence
//   σ_zz = (1/V)·[(−a)(+F) + (+a)(−F)] = −2·a·F/V,  a = R − δ/2,  all other components 0.
// (−2aF/V ≈ −F·2R/V: compression negative in this sign convention.)
TEST(ParticleStress, SphereSqueezedBetweenTwoWalls) {
  one_thread();
  Simulation s;
  const double delta = 1e-6;
  const double H = 2 * (kR - delta);
  s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
  s.walls.push_back(plane(Vec3(0, 0, H), -Vec3::UnitZ()));
  ParticleInit p;
  p.radius = kR;
  p.position = Vec3(0, 0, H / 2);
  const ParticleId id = s.particles.add(p);
  s.params.dt = 1e-9;
  s.init();
  s.step();
  const std::int64_t k = idx(s, id);
  const double kn = s.params.contact.kn;
  // the overlap the engine sees is R − H/2 on each side (computed like the engine does)
  const double d_bot = kR - (H / 2), d_top = kR - (H - H / 2);
  const double F_bot = kn * d_bot, F_top = kn * d_top;
  const double a_bot = kR - 0.5 * d_bot, a_top = kR - 0.5 * d_top;
  Mat3 want = Mat3::Zero();
  want(2, 2) = (-a_bot * F_bot + a_top * -F_top) / sphere_volume(kR);
  expect_sym_near(s.particles.stress[k].matrix(), want, 1e-13, "two walls: sigma vs hand computation");
  EXPECT_NEAR(want(2, 2), -2 * (kR - delta / 2) * kn * delta / sphere_volume(kR), 1e-9 * std::abs(want(2, 2)));
  // the simple estimate −F·2R/V, good to δ/2R = 2e-4
  EXPECT_NEAR(s.particles.stress[k].zz, -kn * delta * 2 * kR / sphere_volume(kR),
              3e-4 * std::abs(want(2, 2)));
  // net force zero (symmetric), wall loads ∓F
  EXPECT_LT(s.particles.f[k].norm(), 1e-9 * F_bot);
  EXPECT_NEAR(s.walls[0].force.z(), -F_bot, 1e-12 * F_bot);
  EXPECT_NEAR(s.walls[1].force.z(), F_top, 1e-12 * F_top);
}

// A moving top wall drags the sphere: one step of the shear spring gives
// Fs = ks·u·dt along +x on the sphere at the top contact (below the Coulomb cap μ·kn·δ),
// so with arm +a·ẑ: σ_xz = (1/V)·½·(a·Fs) and σ_zz as before; the bottom wall (at rest,
// sphere at rest) contributes no shear.
TEST(ParticleStress, ShearFromAMovingWall) {
  one_thread();
  Simulation s;
  const double delta = 1e-6, u = 0.01, dt = 1e-9;
  const double H = 2 * (kR - delta);
  s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ(), 0.5));
  s.walls.push_back(plane(Vec3(0, 0, H), -Vec3::UnitZ(), 0.5));
  s.walls[1].velocity = Vec3(u, 0, 0);
  ParticleInit p;
  p.radius = kR;
  p.position = Vec3(0, 0, H / 2);
  const ParticleId id = s.particles.add(p);
  s.params.dt = dt;
  s.init();
  s.step();
  const std::int64_t k = idx(s, id);
  const double kn = s.params.contact.kn, ks = s.params.contact.ks;
  const double d_bot = kR - (H / 2), d_top = kR - (H - H / 2);
  const double a_bot = kR - 0.5 * d_bot, a_top = kR - 0.5 * d_top;
  const double Fs = ks * u * dt;
  ASSERT_LT(Fs, 0.5 * kn * d_top);  // sticking
  const double V = sphere_volume(kR);
  Mat3 want = Mat3::Zero();
  want(2, 2) = (-a_bot * kn * d_bot - a_top * kn * d_top) / V;
  want(0, 2) = want(2, 0) = 0.5 * a_top * Fs / V;
  expect_sym_near(s.particles.stress[k].matrix(), want, 1e-13, "moving wall: sigma vs hand computation");
  EXPECT_NEAR(s.particles.f[k].x(), Fs, 1e-12 * Fs);
  // the torque of the drag about the centre: (a ẑ) × (Fs x̂) = a·Fs·ŷ
  EXPECT_NEAR(s.particles.t[k].y(), a_top * Fs, 1e-12 * a_top * Fs);
}

// Two spheres of different radii pressed together along a skew direction n (i → j);
// overlap δ, F on i = −kn·δ·n at x_c = x_i + (R_i − δ/2)·n and +kn·δ·n on j at
// x_c = x_j − (R_j − δ/2)·n:
//   σ_i = −(R_i − δ/2)·kn·δ·(n ⊗ n)/V_i,   σ_j = −(R_j − δ/2)·kn·δ·(n ⊗ n)/V_j.
// Both members of the half neighbour list are checked (the second member's share is
// gathered from the pair's slot).
TEST(ParticleStress, TwoSpheresSkewContact) {
  one_thread();
  Simulation s;
  const double Ri = 2.5e-3, Rj = 1.7e-3, delta = 2e-6;
  const Vec3 n = Vec3(1.0, -2.0, 0.5).normalized();
  ParticleInit a, b;
  a.radius = Ri;
  a.position = Vec3(0.01, 0.02, 0.03);
  b.radius = Rj;
  b.position = a.position + (Ri + Rj - delta) * n;
  const ParticleId ia = s.particles.add(a), ib = s.particles.add(b);
  s.params.dt = 1e-9;
  s.init();
  s.step();
  const double kn = s.params.contact.kn;
  const Vec3 d = b.position - a.position;
  const double dd = Ri + Rj - d.norm();  // the overlap as the engine computes it
  const Vec3 nn = d / d.norm();
  const Mat3 nnT = nn * nn.transpose();
  const Mat3 want_i = -(Ri - 0.5 * dd) * kn * dd * nnT / sphere_volume(Ri);
  const Mat3 want_j = -(Rj - 0.5 * dd) * kn * dd * nnT / sphere_volume(Rj);
  expect_sym_near(s.particles.stress[idx(s, ia)].matrix(), want_i, 1e-12, "pair: sigma_i vs hand computation");
  expect_sym_near(s.particles.stress[idx(s, ib)].matrix(), want_j, 1e-12, "pair: sigma_j vs hand computation");
}

// contacts() reports the contact point of the force pass, x_c = x_i(t) + (R_i − δ/2)·n,
// not one built from the positions after the step. A moving pair makes the difference
// v·dt visible; tolerance 1e-15 m (round-off of a sum of a few terms of ~1e-3 m).
TEST(ContactRecords, PointIsTakenAtForceTime) {
  one_thread();
  Simulation s;
  ParticleInit a;
  a.radius = kR;
  a.position = Vec3(0, 0, 0);
  a.velocity = Vec3(1.0, 0.3, 0);
  ParticleInit b = a;
  b.position = Vec3(2 * kR - 1e-6, 0, 0);
  b.velocity = Vec3(-1.0, 0, 0.2);
  const ParticleId ia = s.particles.add(a), ib = s.particles.add(b);
  s.params.dt = 1e-6;  // large on purpose: v·dt = 1e-6 m
  s.init();
  const Vec3 xa = s.particles.x[idx(s, ia)], xb = s.particles.x[idx(s, ib)];
  s.step();
  const auto cs = s.contacts();
  ASSERT_EQ(cs.size(), 1u);
  const ContactRecord& c = cs[0];
  const Vec3 n = (xb - xa).normalized();
  const double delta = 2 * kR - (xb - xa).norm();
  const Vec3 xi = c.id_i == ia ? xa : xb;
  const Vec3 ni = c.id_i == ia ? n : Vec3(-n);
  const Vec3 want = xi + (kR - 0.5 * delta) * ni;
  EXPECT_LT((c.point - want).norm(), 1e-15);
  EXPECT_NEAR(c.overlap, delta, 1e-15);
}
