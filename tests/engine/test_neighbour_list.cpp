// Neighbour list (cell grid + Verlet skin) against brute force, contact history by id
// across rebuilds and re-sorting, and the Particles container (swap-and-pop, stable ids).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <ostream>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "crushbox/physics/fragment_geometry.hpp"
#include "test_support.hpp"

using namespace crushbox;
using namespace crushbox::testing;

namespace {

using PairSet = std::set<std::pair<ParticleId, ParticleId>>;

// Random polydisperse packing: radii uniform in [r0, 2 r0], centres uniform in the cube
// [0, L)³ with L set by the packing fraction `phi` (Σ V_p / L³), so there are many random
// overlaps (including deep ones). No walls.
struct Packing {
  double L = 0;
  std::vector<ParticleInit> p;
};

Packing random_packing(int n, double phi, unsigned seed, double r0 = 1e-3) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ur(r0, 2 * r0), u01(0.0, 1.0);
  Packing pk;
  double vol = 0;
  for (int k = 0; k < n; ++k) {
    ParticleInit q;
    q.radius = ur(rng);
    q.density = 2650.0;
    vol += sphere_volume(q.radius);
    pk.p.push_back(q);
  }
  pk.L = std::cbrt(vol / phi);
  for (auto& q : pk.p) q.position = Vec3(u01(rng), u01(rng), u01(rng)) * pk.L;
  return pk;
}

// These tests run on one thread (fast on a loaded machine); test_determinism shows the
// results are bitwise the same on 2 and 3 threads.
void load(Simulation& s, const Packing& pk, std::array<bool, 3> periodic) {
  one_thread();
  for (const auto& q : pk.p) s.particles.add(q);
  s.domain.periodic = periodic;
  s.domain.lo0 = Vec3::Zero();
  s.domain.hi0 = Vec3::Constant(pk.L);
}

// Separation b − a by minimum image on the periodic axes.
Vec3 min_image(const Vec3& xa, const Vec3& xb, const Vec3& len, const std::array<bool, 3>& per) {
  Vec3 d = xb - xa;
  for (int a = 0; a < 3; ++a)
    if (per[a]) d[a] -= len[a] * std::nearbyint(d[a] / len[a]);
  return d;
}

struct Snapshot {  // by id, taken before a step: what the forces see (r = 0: no such particle)
  std::vector<Vec3> x;
  std::vector<double> r, m;
};

Snapshot snapshot(const Simulation& s) {
  Snapshot sn;
  const std::size_t n = s.particles.size(), ids = static_cast<std::size_t>(s.particles.next_id());
  sn.x.assign(ids, Vec3::Zero());
  sn.r.assign(ids, 0.0);
  sn.m.assign(ids, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto id = static_cast<std::size_t>(s.particles.id[k]);
    sn.x.at(id) = s.particles.x[k];
    sn.r.at(id) = s.particles.r[k];
    sn.m.at(id) = s.particles.m[k];
  }
  return sn;
}

PairSet brute_pairs(const Snapshot& sn, const Vec3& len, const std::array<bool, 3>& per) {
  PairSet out;
  const std::size_t n = sn.x.size();
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      if (sn.r[a] == 0.0 || sn.r[b] == 0.0) continue;
      const Vec3 d = min_image(sn.x[a], sn.x[b], len, per);
      const double rs = sn.r[a] + sn.r[b];
      if (d.squaredNorm() < rs * rs) out.insert({a, b});
    }
  return out;
}

PairSet engine_pairs(const Simulation& s) {
  PairSet out;
  for (const ContactRecord& c : s.contacts())
    if (c.wall < 0) out.insert({std::min(c.id_i, c.id_j), std::max(c.id_i, c.id_j)});
  return out;
}

// Expectation: the set of touching (id, id) pairs of the engine's step equals the brute
// force O(N²) set with the minimum image, exactly.
void expect_same_pairs(const PairSet& eng, const PairSet& bf, const char* what) {
  std::vector<std::pair<ParticleId, ParticleId>> missing, extra;
  std::set_difference(bf.begin(), bf.end(), eng.begin(), eng.end(), std::back_inserter(missing));
  std::set_difference(eng.begin(), eng.end(), bf.begin(), bf.end(), std::back_inserter(extra));
  EXPECT_TRUE(missing.empty() && extra.empty())
      << what << ": " << missing.size() << " pairs missing, " << extra.size() << " extra, of "
      << bf.size() << (missing.empty() ? "" : "; first missing " + std::to_string(missing[0].first) +
                                                   "-" + std::to_string(missing[0].second));
}

struct Case {
  const char* name;
  int n;
  double phi;
  std::array<bool, 3> periodic;
  int cells = 0;  // expected floor(L / (2 r_max + skin)) on the periodic axes; 0 = any
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class NeighbourVsBruteForce : public ::testing::TestWithParam<Case> {};

// One step from rest: pairs, per-particle force and per-particle stress against brute
// force. The brute-force force of each touching pair is crushbox::evaluate_contact on a
// fresh history with zero relative velocity (so only kn·δ along n), summed per particle
// (+F on a, −F on b); the stress is (1/V)·Σ sym((R − δ/2)·n ⊗ F) as docs/spec.md §2.2.
// Tolerance for force and stress: 1e-12 × the particle's Σ|F_c| (resp. Σ a|F_c|/V):
// the two sums add the same terms in a different order and, across a periodic boundary,
// compute the separation as (x_j + L) − x_i instead of (x_j − x_i) + L — round-off only.
TEST_P(NeighbourVsBruteForce, OneStepPairsForcesStress) {
  const Case c = GetParam();
  const Packing pk = random_packing(c.n, c.phi, 12345u + c.n);
  Simulation s;
  load(s, pk, c.periodic);
  s.params.dt = 1e-9;
  s.init();
  if (c.cells > 0) {  // the grid regime the case is meant to exercise
    const double rmax = *std::max_element(s.particles.r.begin(), s.particles.r.end());
    ASSERT_EQ(static_cast<int>(std::floor(pk.L / (2 * rmax + s.params.skin))), c.cells);
  }
  const Snapshot sn = snapshot(s);
  const Vec3 len = Vec3::Constant(pk.L);
  step_recording(s);
  const PairSet bf = brute_pairs(sn, len, c.periodic);
  ASSERT_GT(bf.size(), static_cast<std::size_t>(c.n));  // dense: > 2 contacts per particle
  expect_same_pairs(engine_pairs(s), bf, c.name);

  const std::size_t n = s.particles.size();
  std::vector<Vec3> f(n, Vec3::Zero());
  std::vector<double> fabs(n, 0.0), sabs(n, 0.0);
  std::vector<Sym3> st(n);
  for (const auto& pr : bf) {
    const ParticleId a = pr.first, b = pr.second;
    const Vec3 d = min_image(sn.x[a], sn.x[b], len, c.periodic);
    // (explicit Vec3 conversions: the law's vector type need not be Eigen's)
    const Vec3 nab = d / d.norm(), zero = Vec3::Zero();
    ContactKinematics k;
    k.n = nab;
    k.overlap = sn.r[a] + sn.r[b] - d.norm();
    k.v_rel = zero;
    k.w_rel = zero;
    k.m_eff = effective(sn.m[a], sn.m[b]);
    k.r_eff = effective(sn.r[a], sn.r[b]);
    ContactHistory h;
    const ContactResult res = evaluate_contact(s.params.contact, k, s.params.dt, h);
    const Vec3 F = Vec3(res.force);
    f[a] += F;
    f[b] -= F;
    fabs[a] += F.norm();
    fabs[b] += F.norm();
    const double aa = sn.r[a] - 0.5 * k.overlap, ab = sn.r[b] - 0.5 * k.overlap;
    const double va = sphere_volume(sn.r[a]), vb = sphere_volume(sn.r[b]);
    st[a].add_sym_outer(aa * nab, F, 1.0 / va);
    st[b].add_sym_outer(-ab * nab, -F, 1.0 / vb);
    sabs[a] += std::abs(aa) * F.norm() / va;  // (deep random overlaps can make a < 0)
    sabs[b] += std::abs(ab) * F.norm() / vb;
  }
  double worst_f = 0, worst_s = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto id = static_cast<std::size_t>(s.particles.id[k]);
    const double scale = fabs[id] > 0 ? fabs[id] : 1.0;
    worst_f = std::max(worst_f, (s.particles.f[k] - f[id]).norm() / scale);
    const double sscale = sabs[id] > 0 ? sabs[id] : 1.0;
    const double es = (s.particles.stress[k].matrix() - st[id].matrix()).cwiseAbs().maxCoeff() / sscale;
    worst_s = std::max(worst_s, es);
    // central forces from rest: no torque
    EXPECT_LT(s.particles.t[k].norm(), 1e-12 * scale * 2 * sn.r[id]);
  }
  EXPECT_LT(worst_f, 1e-12) << c.name;
  EXPECT_LT(worst_s, 1e-12) << c.name;
  report((std::string(c.name) + " worst force rel. error").c_str(), worst_f, 0.0);
  report((std::string(c.name) + " worst stress rel. error").c_str(), worst_s, 0.0);
  report((std::string(c.name) + " touching pairs").c_str(), static_cast<double>(bf.size()), 0.0);
}

INSTANTIATE_TEST_SUITE_P(
    Packings, NeighbourVsBruteForce,
    ::testing::Values(
        Case{"open_2000", 2000, 0.5, {false, false, false}},
        Case{"periodic_xyz_2000", 2000, 0.5, {true, true, true}},
        Case{"periodic_y_2000", 2000, 0.5, {false, true, false}},
        Case{"periodic_xyz_300", 300, 0.5, {true, true, true}},
        // 3 ≤ L / (2 r_max + skin) < 4: 3 cells per periodic axis, the smallest stencil
        // grid; every cell's stencil wraps across a boundary
        Case{"periodic_xyz_3cells", 90, 0.43, {true, true, true}, 3},
        // 2 ≤ L / cut < 3: the engine uses 1 cell per axis and the minimum image
        Case{"periodic_xyz_1cell", 40, 0.5, {true, true, true}, 2},
        Case{"periodic_z_1cell", 40, 0.5, {false, false, true}, 2}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

// Moving particles: many steps with random velocities, so that the list is rebuilt
// several times, particles are re-sorted and cross periodic boundaries (and get wrapped).
// Springs are made very soft (kn = ks = 1 N/m) so the motion stays ballistic-like: the
// test is about geometry. Every 100 steps the touching pairs of the step are compared with
// brute force on the configuration the step saw. Expectation: identical sets.
TEST_P(NeighbourVsBruteForce, ManyStepsWithRebuilds) {
  const Case c = GetParam();
  const Packing pk = random_packing(c.n, c.phi, 777u + c.n);
  Simulation s;
  load(s, pk, c.periodic);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> nd(0.0, 0.5);
  for (std::size_t k = 0; k < s.particles.size(); ++k) {
    s.particles.v[k] = Vec3(nd(rng), nd(rng), nd(rng));
    s.particles.w[k] = Vec3(nd(rng), nd(rng), nd(rng)) * 300.0;
  }
  s.params.contact.kn = s.params.contact.ks = 1.0;
  s.params.dt = 2e-6;
  s.init();
  const Vec3 len = Vec3::Constant(pk.L);
  for (int block = 0; block < 10; ++block) {
    s.run(99);
    const Snapshot sn = snapshot(s);
    step_recording(s);
    expect_same_pairs(engine_pairs(s), brute_pairs(sn, len, c.periodic), c.name);
  }
  // 2000 steps × 2e-6 s × ~0.8 m/s ≈ 1.6 mm of travel against a 0.2 mm skin
  EXPECT_GT(s.rebuild_count(), 3);
  report((std::string(c.name) + " rebuilds in 1000 steps").c_str(), static_cast<double>(s.rebuild_count()), 0.0);
}

// Growing radii (fragments expand after a crush): particles at rest whose radii grow by
// 40 % over 1000 steps, with no call that forces a rebuild. The growth must use up the
// skin like a displacement; expectation: the touching pairs equal brute force every 50
// steps, and the list was rebuilt along the way.
TEST(NeighbourGrowth, GrowingRadiiKeepTheListComplete) {
  const Packing pk = random_packing(600, 0.3, 4321u);
  for (const std::array<bool, 3> per : {std::array<bool, 3>{false, false, false}, std::array<bool, 3>{true, true, true}}) {
    Simulation s;
    load(s, pk, per);
    s.params.contact.kn = s.params.contact.ks = 1.0;  // geometry test: no motion to speak of
    s.params.dt = 1e-6;
    s.init();
    const Vec3 len = Vec3::Constant(pk.L);
    std::vector<double> r0 = s.particles.r;  // by slot at start; grow by id below
    std::vector<double> r_by_id(s.particles.size());
    for (std::size_t k = 0; k < s.particles.size(); ++k) r_by_id[s.particles.id[k]] = r0[k];
    for (int step = 1; step <= 1000; ++step) {
      const double g = 1.0 + 0.4 * step / 1000.0;
      for (std::size_t k = 0; k < s.particles.size(); ++k)
        if (s.particles.id[k] % 2 == 0) s.particles.set_radius(k, g * r_by_id[s.particles.id[k]]);
      if (step % 50 == 0) {
        const Snapshot sn = snapshot(s);
        step_recording(s);
        expect_same_pairs(engine_pairs(s), brute_pairs(sn, len, per), per[0] ? "periodic" : "open");
      } else {
        s.step();
      }
    }
    EXPECT_GT(s.rebuild_count(), 2);
  }
}

// ---------------------------------------------------------------- history across rebuilds

// A dense periodic packing (300 spheres) with soft springs (kn = ks = 20 N/m), μ = 0.5,
// rolling resistance on (μr = 0.1), random velocities and spins: the shear and rolling
// springs of long-lasting contacts are loaded (some at the Coulomb cap, some not) while
// particles move by several skins. Run A: large skin (1 mm, half the
// largest radius: a few rebuilds, many non-touching candidates, a coarser grid). Run B:
// skin 1e-12 m (a rebuild, re-sort and history hand-over at every step).
// Expectation: history is keyed by id, so A and B follow the same trajectory; they differ
// only in the order of the force sums (different cell grids and sort orders) — round-off
// growing slowly. Tolerance: max |x_A − x_B| < 1e-12·L after 1000 steps.
// Sensitivity: run C is A with the history wiped once (set_history({}) at step 500); it
// must differ from A by far more (> 1e-8·L), or the comparison would prove nothing.
TEST(ContactHistory, SurvivesRebuildsAndResorting) {
  const Packing pk = random_packing(300, 0.45, 4242u);
  auto make = [&](double skin) {
    auto s = std::make_unique<Simulation>();
    load(*s, pk, {true, true, true});
    std::mt19937_64 rng(7);
    std::normal_distribution<double> nd(0.0, 0.3);
    for (std::size_t k = 0; k < s->particles.size(); ++k) {
      s->particles.v[k] = Vec3(nd(rng), nd(rng), nd(rng));
      s->particles.w[k] = Vec3(nd(rng), nd(rng), nd(rng)) * 200.0;
    }
    s->params.contact.kn = s->params.contact.ks = 20.0;
    s->params.contact.mu = 0.5;
    s->params.contact.mu_roll = 0.1;
    s->params.contact.rolling = true;
    s->params.dt = 2e-6;
    s->params.skin = skin;
    s->init();
    return s;
  };
  auto A = make(1e-3), B = make(1e-12), C = make(1e-3);
  A->run(1000);
  B->run(1000);
  C->run(500);
  C->set_history({});
  C->run(500);
  EXPECT_LT(A->rebuild_count(), 30);
  EXPECT_GT(A->rebuild_count(), 1);
  EXPECT_EQ(B->rebuild_count(), 1000);
  // history is really loaded: a good fraction of the touching contacts carry springs
  std::size_t loaded = 0;
  for (const auto& e : A->history()) loaded += Vec3(e.h.shear_force).norm() > 0;
  EXPECT_GT(loaded, 300u);
  double dAB = 0, dAC = 0, dvAB = 0, vmax = 0;
  for (std::size_t k = 0; k < A->particles.size(); ++k) {
    const ParticleId id = A->particles.id[k];
    // positions may sit in different periodic images (wrapping happens at rebuilds)
    const Vec3 xa = A->particles.x[k];
    dAB = std::max(dAB, min_image(xa, pos(*B, id), Vec3::Constant(pk.L), {true, true, true}).norm());
    dAC = std::max(dAC, min_image(xa, pos(*C, id), Vec3::Constant(pk.L), {true, true, true}).norm());
    dvAB = std::max(dvAB, (A->particles.v[k] - vel(*B, id)).norm());
    vmax = std::max(vmax, A->particles.v[k].norm());
  }
  EXPECT_LT(dAB, 1e-12 * pk.L);
  EXPECT_GT(dAC, 1e-8 * pk.L);
  report("history: max |x_A - x_B| / L", dAB / pk.L, 0.0);
  report("history: max |v_A - v_B| / v_max", dvAB / vmax, 0.0);
  report("history wiped once: max |x_A - x_C| / L", dAC / pk.L, 0.0);
  report("history: rebuilds A (skin 1 mm)", static_cast<double>(A->rebuild_count()), 0.0);
  // and pair_history agrees with history() by id (orientation: force on the first id)
  int checked = 0;
  for (const auto& e : A->history()) {
    if (e.b < 0 || checked > 50) continue;
    ContactHistory h1, h2;
    ASSERT_TRUE(A->pair_history(e.a, e.b, h1));
    ASSERT_TRUE(A->pair_history(e.b, e.a, h2));
    EXPECT_EQ(Vec3(h1.shear_force), Vec3(e.h.shear_force));
    EXPECT_EQ(Vec3(h2.shear_force), -Vec3(e.h.shear_force));
    EXPECT_EQ(Vec3(h2.rolling_moment), -Vec3(e.h.rolling_moment));
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

// History also survives a change of the particle set (fragmentation path):
// begin_particle_change(), remove a particle (swap-and-pop: the last particle takes its
// slot, so indices change), add a new one, step on. Run A keeps the set; run B (a copy of
// A at step 300) removes a far-away, isolated particle and adds another far away, so the
// physics of the packing is unchanged. Expectation: A and B follow the same trajectory and
// carry the same history keys; tolerance 1e-12·L on positions (order of sums only).
TEST(ContactHistory, SurvivesParticleRemovalAndAddition) {
  Packing pk = random_packing(300, 0.45, 5151u);
  ParticleInit ghost;
  ghost.radius = 1e-3;
  ghost.position = Vec3(5 * pk.L, 0.5 * pk.L, 0.5 * pk.L);
  pk.p.insert(pk.p.begin() + 10, ghost);  // id 10: not the last slot
  Simulation A;
  load(A, pk, {false, false, false});
  std::mt19937_64 rng(11);
  std::normal_distribution<double> nd(0.0, 0.3);
  for (std::size_t k = 0; k < A.particles.size(); ++k) {
    if (A.particles.id[k] == 10) continue;
    A.particles.v[k] = Vec3(nd(rng), nd(rng), nd(rng));
    A.particles.w[k] = Vec3(nd(rng), nd(rng), nd(rng)) * 200.0;
  }
  A.params.contact.kn = A.params.contact.ks = 20.0;
  A.params.dt = 2e-6;
  A.params.skin = 2e-4;
  A.init();
  A.run(300);
  Simulation B = A;
  const auto hist_before = B.history();
  B.begin_particle_change();
  B.particles.remove(10);
  ParticleInit far = ghost;
  far.position = Vec3(-5 * pk.L, 0.5 * pk.L, 0.5 * pk.L);
  const ParticleId fresh = B.particles.add(far);
  EXPECT_EQ(fresh, static_cast<ParticleId>(pk.p.size()));  // a new id, 10 is not reused
  // while the set is changing, history() reports the archive
  EXPECT_EQ(B.history().size(), hist_before.size());
  A.run(300);
  B.run(300);
  double dmax = 0;
  for (std::size_t k = 0; k < A.particles.size(); ++k) {
    const ParticleId id = A.particles.id[k];
    if (id == 10) continue;
    dmax = std::max(dmax, (A.particles.x[k] - pos(B, id)).norm());
  }
  EXPECT_LT(dmax, 1e-12 * pk.L);
  const auto ha = A.history(), hb = B.history();
  ASSERT_EQ(ha.size(), hb.size());
  ASSERT_GT(ha.size(), 100u);
  double hmax = 0, hscale = 0;
  for (std::size_t e = 0; e < ha.size(); ++e) {
    ASSERT_EQ(ha[e].a, hb[e].a);
    ASSERT_EQ(ha[e].b, hb[e].b);
    hmax = std::max(hmax, (Vec3(ha[e].h.shear_force) - Vec3(hb[e].h.shear_force)).norm());
    hscale = std::max(hscale, Vec3(ha[e].h.shear_force).norm());
  }
  EXPECT_LT(hmax, 1e-9 * hscale);
  report("removal: max |x_A - x_B| / L", dmax / pk.L, 0.0);
  report("removal: max shear-spring difference / max spring", hmax / hscale, 0.0);
}

// ---------------------------------------------------------------- Particles

// Swap-and-pop removal keeps the id → index map right; ids are never reused by add();
// fields move with their particle.
TEST(Particles, SwapAndPopKeepsIdMapAndIdsAreNeverReused) {
  Particles P;
  std::map<ParticleId, double> radius;  // ground truth by id
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(1e-3, 2e-3);
  auto add = [&]() {
    ParticleInit q;
    q.radius = u(rng);
    q.position = Vec3::Constant(q.radius);
    const ParticleId id = P.add(q);
    EXPECT_EQ(radius.count(id), 0u) << "id " << id << " reused";
    radius[id] = q.radius;
    return id;
  };
  auto check = [&]() {
    ASSERT_EQ(P.size(), radius.size());
    for (const auto& kv : radius) {
      const std::int64_t k = P.index_of(kv.first);
      ASSERT_GE(k, 0);
      EXPECT_EQ(P.id[k], kv.first);
      EXPECT_EQ(P.r[k], kv.second);
      EXPECT_EQ(P.x[k], Vec3::Constant(kv.second));
      EXPECT_EQ(P.m[k], 2650.0 * sphere_volume(kv.second));
    }
  };
  for (int k = 0; k < 20; ++k) add();
  check();
  std::vector<ParticleId> removed;
  for (ParticleId id : {5, 19, 0, 7, 18, 3}) {  // middle, last, first, ...
    P.remove(id);
    radius.erase(id);
    removed.push_back(id);
    check();
  }
  for (ParticleId id : removed) EXPECT_EQ(P.index_of(id), -1);
  EXPECT_THROW(P.remove(5), std::invalid_argument);       // already removed
  EXPECT_THROW(P.remove(1000), std::invalid_argument);    // never existed
  {
    ParticleInit q;
    q.radius = 1e-3;
    EXPECT_THROW(P.add_with_id(5, q), std::invalid_argument);  // a removed id stays retired
  }
  EXPECT_EQ(P.index_of(-3), -1);
  for (int k = 0; k < 10; ++k) EXPECT_GE(add(), 20);      // fresh ids only
  check();
  // remove everything, in random order, then add again
  std::vector<ParticleId> ids;
  for (const auto& kv : radius) ids.push_back(kv.first);
  std::shuffle(ids.begin(), ids.end(), rng);
  for (ParticleId id : ids) { P.remove(id); radius.erase(id); check(); }
  EXPECT_EQ(P.size(), 0u);
  EXPECT_EQ(add(), 30);
  check();
  // add_with_id refuses a live id
  ParticleInit q;
  q.radius = 1e-3;
  EXPECT_THROW(P.add_with_id(30, q), std::invalid_argument);
  // permute keeps the map
  for (int k = 0; k < 5; ++k) add();
  std::vector<std::uint32_t> order(P.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<std::uint32_t>(order.size() - 1 - k);
  P.permute(order);
  check();
}

}  // namespace

// Crushing without a search (Simulation::note_fragments): particles are replaced by their
// four Apollonian children (the first in the parent's slot, three appended), in batches
// that include touching neighbours crushed together and a child crushed again, while the
// children grow to 2.2 times their birth radius over 300 steps (beyond the real 1.4, so
// that a fragment's reach leaves its parent's candidate shell and only the skin criterion
// can keep the list complete) and everything moves slowly. Expectation, at every third
// step of 600 and every step just after a batch: the touching pairs of the patched list
// equal brute force exactly; and the same run with a full rebuild after every batch
// (begin_particle_change) gives the same contacts and, to round-off (1e-9 of the largest
// force), the same forces, so the patch changes the summation order only.
namespace {
struct CrushRun {
  Simulation s;
  struct Growing { ParticleId id; double r0; int born; };
  std::vector<Growing> growing;
  void crush(ParticleId pid, bool rebuild, int step) {
    Particles& P = s.particles;
    const std::size_t k = static_cast<std::size_t>(P.index_of(pid));
    const SphereState parent{P.x[k], P.v[k], P.w[k], P.r[k], P.m[k]};
    const auto kids = apollonian_children(parent, fragment_rotation(3, pid));
    if (rebuild) s.begin_particle_change();
    const std::size_t first_new = P.size();
    for (int c = 0; c < 4; ++c) {
      ParticleInit q;
      q.position = kids[c].x;
      q.velocity = kids[c].v;
      q.spin = kids[c].w;
      q.radius = kids[c].r;
      q.mass = kids[c].m;
      q.mass_scale = 4.0;
      const ParticleId cid = c == 0 ? P.replace(pid, q) : P.add(q);
      growing.push_back({cid, q.radius, step});
    }
    if (!rebuild) s.note_fragments(k, parent.x, first_new, 3);
  }
  void grow(int step) {
    for (const Growing& g : growing) {
      const std::int64_t k = s.particles.index_of(g.id);
      const double ramp = std::min(1.0, (step - g.born) / 300.0);
      if (k >= 0) s.particles.set_radius(static_cast<std::size_t>(k), g.r0 * (1.0 + 1.2 * ramp));
    }
  }
};
}  // namespace

TEST(NeighbourCrush, PatchedListEqualsBruteForceAndAFullRebuild) {
  const Packing pk = random_packing(800, 0.45, 4242u);
  const std::array<bool, 3> per{true, true, true};
  auto setup = [&](CrushRun& r) {
    load(r.s, pk, per);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> nd(0.0, 0.03);  // slow: the growth, not the motion, uses up the skin
    for (std::size_t k = 0; k < r.s.particles.size(); ++k) r.s.particles.v[k] = Vec3(nd(rng), nd(rng), nd(rng));
    r.s.params.contact.kn = r.s.params.contact.ks = 1.0;  // soft: a geometry test
    r.s.params.dt = 2e-6;
    r.s.init();
    r.s.step();
  };
  CrushRun a, b;
  setup(a);
  setup(b);
  // the touching partners of particle 10 are crushed with it in the first batch
  std::vector<ParticleId> batch1{10};
  step_recording(a.s);
  step_recording(b.s);
  for (const ContactRecord& c : a.s.contacts())
    if (c.wall < 0 && (c.id_i == 10 || c.id_j == 10)) batch1.push_back(c.id_i == 10 ? c.id_j : c.id_i);
  ASSERT_GE(batch1.size(), 2u);
  const Vec3 len = Vec3::Constant(pk.L);
  for (int step = 0; step < 600; ++step) {
    std::vector<ParticleId> batch;
    if (step == 0) batch = batch1;
    if (step == 100) batch = {500, 501, 502, 711};
    if (step == 200) batch = {a.growing.front().id, 600};  // a child crushes again
    std::sort(batch.begin(), batch.end());
    for (ParticleId pid : batch) {
      a.crush(pid, false, step);
      b.crush(pid, true, step);
    }
    a.grow(step);
    b.grow(step);
    if (step % 100 > 5 && step % 3 != 0) {  // not checked: the next one will tell
      a.s.step();
      b.s.step();
      continue;
    }
    const Snapshot sn = snapshot(a.s), snb = snapshot(b.s);
    step_recording(a.s);
    step_recording(b.s);
    // siblings are born exactly tangent: whether they touch is decided by round-off
    auto decided = [&](PairSet ps, const Snapshot& z) {
      for (auto it = ps.begin(); it != ps.end();)
        it = std::abs(min_image(z.x[it->first], z.x[it->second], len, per).norm() - z.r[it->first] - z.r[it->second]) < 1e-12
                 ? ps.erase(it) : std::next(it);
      return ps;
    };
    const PairSet pa = decided(engine_pairs(a.s), sn);
    expect_same_pairs(pa, decided(brute_pairs(sn, len, per), sn), "patched");
    expect_same_pairs(decided(engine_pairs(b.s), snb), decided(brute_pairs(snb, len, per), snb), "rebuilt");
    ASSERT_EQ(pa, decided(engine_pairs(b.s), snb)) << "step " << step;
    if (::testing::Test::HasFailure()) return;
  }
  double fmax = 0.0, dmax = 0.0;
  for (std::size_t k = 0; k < a.s.particles.size(); ++k) {
    const std::int64_t kb = b.s.particles.index_of(a.s.particles.id[k]);
    ASSERT_GE(kb, 0);
    fmax = std::max(fmax, a.s.particles.f[k].norm());
    dmax = std::max(dmax, (a.s.particles.f[k] - b.s.particles.f[kb]).norm());
  }
  EXPECT_LE(dmax, 1e-9 * fmax);
  EXPECT_GT(a.s.patch_count(), 2);
  EXPECT_LT(a.s.rebuild_count(), b.s.rebuild_count());
  report("crush patches (patched run)", static_cast<double>(a.s.patch_count()), 3.0);
  report("rebuilds: patched run / rebuilt run", static_cast<double>(a.s.rebuild_count()),
         static_cast<double>(b.s.rebuild_count()));
}
