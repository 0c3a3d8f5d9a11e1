// `crushbox bench`: the peers' throughput workload (../shared/bench/peers): a dense
// periodic packing of 5 mm spheres under constant-volume pure shear (x compressed at
// 1/s, y extended, z fixed), dt = 1e-7 s, the full contact law (linear normal with
// viscous damping, incremental shear spring with Coulomb cap, rolling resistance) and
// the per-particle stress accumulation. 500 untimed steps, then timed windows.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.hpp"
#include "crushbox/core/simulation.hpp"
#include "crushbox/io/lammps_data.hpp"

namespace crushbox::app {
namespace {

constexpr double kDiameter = 5.0e-3;  // [m]
constexpr double kDensity = 2650.0;   // [kg/m³]
constexpr double kDt = 1.0e-7;        // [s]
constexpr double kRate = 1.0;         // pure-shear strain rate [1/s]
constexpr double kEtaN = 1.085e6;     // peers' damping: η·m* per unit velocity [1/s]
constexpr double kPeerSkin = 5.0e-4;  // the peers' neighbour skin [m]

struct Packing {
  Vec3 lo, hi;
  std::vector<Vec3> x;
  std::vector<double> r;
};

// Contact law of shear.lmp expressed in crushbox's parameters: LAMMPS' damping force
// η·m*·v equals a dashpot 2β√(m*·kn)·v with β = η√m* / (2√kn) (equal spheres).
ContactParams bench_contact() {
  ContactParams p;
  p.kn = p.ks = 5.5e8;
  p.mu = 0.5;
  p.mu_roll = 0.1;
  const double m = kDensity * sphere_volume(0.5 * kDiameter);
  const double m_eff = 0.5 * m;
  p.beta_n = p.beta_s = kEtaN * std::sqrt(m_eff) / (2.0 * std::sqrt(p.kn));
  p.rolling = true;
  return p;
}

// Sets up the benchmark system on a packing, with the affine velocity field of the
// deformation: vx = −rate·(x − xc), vy = +rate·(y − yc).
void setup(Simulation& s, const Packing& pk, const ContactParams& cp, double dt, double alpha,
           double skin = kPeerSkin) {
  s = Simulation{};
  s.domain.periodic = {true, true, true};
  s.domain.lo0 = pk.lo;
  s.domain.hi0 = pk.hi;
  s.domain.shear = PureShear{true, 0, 1, kRate};
  const Vec3 c = s.domain.centre();
  for (std::size_t k = 0; k < pk.x.size(); ++k) {
    ParticleInit p;
    p.position = pk.x[k];
    p.radius = pk.r[k];
    p.density = kDensity;
    p.velocity = Vec3(-kRate * (pk.x[k].x() - c.x()), kRate * (pk.x[k].y() - c.y()), 0.0);
    s.particles.add(p);
  }
  s.params.contact = cp;
  s.params.dt = dt;
  s.params.skin = skin;
  s.params.local_damping = alpha;
  s.params.record_contacts = false;  // contact records are output work, not part of the step
  s.init();
}

double mean_coordination(const Simulation& s) {
  const auto& z = s.coordination();
  double sum = 0.0;
  for (auto v : z) sum += v;
  return z.empty() ? 0.0 : sum / static_cast<double>(z.size());
}

// Builds a dense random packing of n spheres: random sequential placement at solid
// fraction 0.35 in a periodic cube, frictionless affine compression to 0.64 with local
// damping, then relaxation with the benchmark law. Seeded: the same n gives the same packing.
Packing make_packing(int n, unsigned seed) {
  const double r = 0.5 * kDiameter;
  const double phi0 = 0.35, phi1 = 0.64;
  const double vs = sphere_volume(r);
  double len = std::cbrt(n * vs / phi0);
  Packing pk;
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // random sequential addition with a cell hash (periodic)
  const int nc = std::max(1, static_cast<int>(len / (2 * r)));
  const double cs = len / nc;
  std::vector<std::vector<int>> cells(static_cast<std::size_t>(nc) * nc * nc);
  auto cell_of = [&](const Vec3& p, int a) { return std::clamp(static_cast<int>(p[a] / cs), 0, nc - 1); };
  long attempts = 0;
  while (static_cast<int>(pk.x.size()) < n) {
    if (++attempts > 1000L * n) throw std::runtime_error("bench packing: random placement failed");
    const Vec3 p(u(gen) * len, u(gen) * len, u(gen) * len);
    bool ok = true;
    const int ci = cell_of(p, 0), cj = cell_of(p, 1), ck = cell_of(p, 2);
    for (int dk = -1; dk <= 1 && ok; ++dk)
      for (int dj = -1; dj <= 1 && ok; ++dj)
        for (int di = -1; di <= 1 && ok; ++di) {
          const int a = (ci + di + nc) % nc, b = (cj + dj + nc) % nc, c = (ck + dk + nc) % nc;
          for (int q : cells[(static_cast<std::size_t>(c) * nc + b) * nc + a]) {
            Vec3 d = pk.x[q] - p;
            for (int ax = 0; ax < 3; ++ax) d[ax] -= len * std::nearbyint(d[ax] / len);
            if (d.squaredNorm() < 4 * r * r) { ok = false; break; }
          }
        }
    if (!ok) continue;
    cells[(static_cast<std::size_t>(ck) * nc + cj) * nc + ci].push_back(static_cast<int>(pk.x.size()));
    pk.x.push_back(p);
    pk.r.push_back(r);
  }
  pk.lo = Vec3::Zero();
  pk.hi = Vec3::Constant(len);

  // frictionless compression: rescale box and positions a little every step
  Simulation s;
  ContactParams soft = bench_contact();
  soft.mu = 0.0;
  soft.rolling = false;
  setup(s, pk, soft, 2.0e-7, 0.7);
  s.domain.shear.on = false;
  for (std::size_t k = 0; k < s.particles.size(); ++k) s.particles.v[k].setZero();
  const int nsteps = 20000;
  const double total = std::cbrt(phi0 / phi1);  // final/initial length
  const double f = std::pow(total, 1.0 / nsteps);
  for (int k = 0; k < nsteps; ++k) {
    const Vec3 c = s.domain.centre();
    s.domain.lo0 = c + f * (s.domain.lo0 - c);
    s.domain.hi0 = c + f * (s.domain.hi0 - c);
    for (auto& x : s.particles.x) x = c + f * (x - c);
    s.step();
  }
  for (int k = 0; k < 5000; ++k) s.step();  // relax at constant volume
  pk.lo = s.domain.lo0;
  pk.hi = s.domain.hi0;
  // relaxation with the frictional benchmark law under the benchmark shear
  setup(s, {pk.lo, pk.hi, s.particles.x, s.particles.r}, bench_contact(), kDt, 0.0);
  s.run(5000);
  pk.lo = s.domain.lo(s.time());
  pk.hi = pk.lo + s.domain.length(s.time());
  pk.x = s.particles.x;
  pk.r = s.particles.r;
  for (auto& x : pk.x)
    for (int a = 0; a < 3; ++a) x[a] = pk.lo[a] + std::fmod(std::fmod(x[a] - pk.lo[a], pk.hi[a] - pk.lo[a]) + (pk.hi[a] - pk.lo[a]), pk.hi[a] - pk.lo[a]);
  return pk;
}

Packing replicate(const Packing& base, int k) {
  Packing out;
  const Vec3 l = base.hi - base.lo;
  out.lo = base.lo;
  out.hi = base.lo + k * l;
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (int c = 0; c < k; ++c)
        for (std::size_t q = 0; q < base.x.size(); ++q) {
          out.x.push_back(base.x[q] + Vec3(a * l.x(), b * l.y(), c * l.z()));
          out.r.push_back(base.r[q]);
        }
  return out;
}

Packing read_packing(const std::string& path) {
  const LammpsData d = read_lammps_data(path);
  Packing pk{d.lo, d.hi, {}, {}};
  for (const auto& a : d.atoms) {
    pk.x.push_back(a.x);
    pk.r.push_back(0.5 * a.diameter);
  }
  return pk;
}

int timed_steps(std::size_t n) { return n <= 4000 ? 5000 : (n <= 30000 ? 1500 : std::max(200, static_cast<int>(5e7 / n))); }

void run_case(const Packing& pk, int threads, int repeats, int steps_override, double skin) {
  omp_set_num_threads(threads);
  Simulation s;
  setup(s, pk, bench_contact(), kDt, 0.0, skin);
  s.run(500);  // untimed warm-up: rebuilds contact history
  const double z0 = mean_coordination(s);
  const int nrun = steps_override > 0 ? steps_override : timed_steps(pk.x.size());
  std::vector<double> rates;
  for (int rep = 0; rep < repeats; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    s.run(nrun);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rates.push_back(static_cast<double>(pk.x.size()) * nrun / sec);
  }
  const double z1 = mean_coordination(s);
  std::sort(rates.begin(), rates.end());
  const double med = rates[rates.size() / 2];
  std::printf("crushbox N=%zu threads=%d contacts/particle=%.2f particle-steps/s=%.3g "
              "(median of %d; min %.3g max %.3g; per-thread %.3g; rebuilds %lld; skin %.2g mm)\n",
              pk.x.size(), threads, 0.5 * (z0 + z1), med, repeats, rates.front(), rates.back(),
              med / threads, static_cast<long long>(s.rebuild_count()), skin * 1e3);
  std::fflush(stdout);
}

}  // namespace

std::function<int()> add_bench_command(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "throughput on the peers' workload (particle-steps/s)");
  struct Opts {
    std::vector<int> sizes{4000, 30000};
    std::vector<int> threads{1, 2};
    std::string packing;
    int repeats = 3;
    int steps = 0;
    unsigned seed = 4242;
    double skin_mm = kPeerSkin * 1e3;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("--sizes", o->sizes, "particle counts of self-built packings")->check(CLI::PositiveNumber);
  sub->add_option("--threads", o->threads, "thread counts to run")->check(CLI::PositiveNumber);
  sub->add_option("--packing", o->packing, "LAMMPS data file (atom_style sphere) to run instead")
      ->check(CLI::ExistingFile);
  sub->add_option("--repeats", o->repeats, "timed windows per case (median reported)")->check(CLI::PositiveNumber);
  sub->add_option("--steps", o->steps, "timed steps per window (default: 5000 for N<=4000, 1500 for N<=30000)");
  sub->add_option("--seed", o->seed, "seed of the self-built packing");
  sub->add_option("--skin-mm", o->skin_mm, "neighbour skin [mm] (default: the peers' 0.5)")
      ->check(CLI::PositiveNumber);
  return [sub, o]() {
    if (!sub->parsed()) return -1;
    std::vector<Packing> cases;
    if (!o->packing.empty()) {
      cases.push_back(read_packing(o->packing));
    } else {
      for (int n : o->sizes) {
        // like the peers: sizes above 4000 are periodic replicas of a 3750-sphere base
        if (n > 4000 && n % 3750 == 0 && std::cbrt(n / 3750.0) == std::round(std::cbrt(n / 3750.0))) {
          cases.push_back(replicate(make_packing(3750, o->seed), static_cast<int>(std::round(std::cbrt(n / 3750.0)))));
        } else {
          cases.push_back(make_packing(n, o->seed));
        }
      }
    }
    for (const auto& pk : cases)
      for (int t : o->threads) run_case(pk, t, o->repeats, o->steps, o->skin_mm * 1e-3);
    return 0;
  };
}

}  // namespace crushbox::app
