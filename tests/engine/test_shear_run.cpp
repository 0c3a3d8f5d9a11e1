// `crushbox shear` on the consolidated smoke specimen (fixture from test_shear_prepare):
// the servo holds the axial stress (mean deviation < 1 %), no particle leaves the box,
// provenance is recorded, and a run killed (SIGKILL) and resumed gives the bytes of the
// uninterrupted run, also across thread counts — with crushing on (smoke_resume.yaml), so
// that crushing is shown thread-independent (2 threads vs 1) and resumable mid-growth.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "crushbox/io/hdf5.hpp"
#include "crushbox/io/shear_config.hpp"
#include "crushbox/physics/crush_criterion.hpp"
#include "shear_test_support.hpp"

using namespace shear_test;
using namespace crushbox;

namespace {

// Every series sample has no particle outside and the full count; the final centres lie in
// the lower box or in the upper box displaced by the final u (box from the resolved config).
void expect_nobody_left_the_box(const h5::Group& root, double u_end) {
  const nlohmann::json cfg = nlohmann::json::parse(root.attr_string("config"));
  const double W = cfg["box"]["width_mm"].get<double>() * 1e-3, H = cfg["box"]["height_mm"].get<double>() * 1e-3;
  const h5::Group s = root.group("series");
  const auto u = s.read<double>("shear_displacement").data;
  const auto outside = s.read<std::int64_t>("outside").data;
  const auto count = s.read<std::int64_t>("particle_count").data;
  const auto inertial = s.read<double>("inertial_number").data;
  ASSERT_GE(u.size(), 10u);
  EXPECT_NEAR(u.back(), u_end, 1e-6);
  const auto n0 = root.group("consolidation").attr_int64("particles");
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_EQ(outside[k], 0) << "at u = " << u[k];
    EXPECT_EQ(count[k], n0);
    EXPECT_GT(inertial[k], 0.0);
  }
  const auto x = root.group("final/particles").read<double>("x");
  const double uf = u.back();
  for (std::size_t k = 0; k < x.rows(); ++k) {
    const double px = x(k, 0), py = x(k, 1), pz = x(k, 2);
    EXPECT_LE(std::abs(py), W / 2);
    if (pz < H / 2) EXPECT_LE(std::abs(px), W / 2);
    else EXPECT_TRUE(px >= -W / 2 + uf && px <= W / 2 + uf);
  }
}

struct Dir {
  std::string path;
  explicit Dir(const std::string& name) : path(fixture(name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  std::string operator/(const std::string& n) const { return path + "/" + n; }
};

// Starts `crushbox shear CFG --state STATE -o RES` on one thread and kills it (SIGKILL) once
// its checkpoint exists and `after` has passed; leaves the checkpoint and no result.
void kill_after_checkpoint(const Dir& d, const std::string& cfg, const std::string& state, const std::string& res,
                           std::chrono::milliseconds after) {
  std::fflush(stdout);  // else the child's freopen flushes the parent's buffered lines a second time
  std::fflush(stderr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = d / "killed.log";
    freopen(log.c_str(), "w", stderr);
    freopen(log.c_str(), "a", stdout);
    setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    execl(CRUSHBOX_EXE, CRUSHBOX_EXE, "shear", cfg.c_str(), "--state", state.c_str(), "-o", res.c_str(), "--threads",
          "1", "--no-provenance", static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string ckpt = res + ".ckpt.h5";
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(after);
  kill(pid, SIGKILL);
  int st = 0;
  waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFSIGNALED(st)) << "the run ended before it could be killed: " << read_bytes(d / "killed.log");
  ASSERT_FALSE(fs::exists(res));
  ASSERT_TRUE(fs::exists(ckpt));
}

// The stress history (docs/shear.md, "Stress histories") against the crush criterion: the
// crush check runs every step on the stresses the history takes in, so an original crushed
// exactly when its largest stress reached its strength, and at that largest stress (bit for
// bit); every survivor's largest stress stayed below its strength.
struct HistoryCheck {
  std::size_t originals = 0, crushed = 0, survivors = 0;
};
HistoryCheck check_stress_history(const h5::Group& root, const std::string& cfg_path) {
  HistoryCheck out;
  const LoadedShearConfig lc = load_shear_config(cfg_path);
  EXPECT_EQ(lc.cfg.crushing.check_every, 1);
  const h5::Group sh = root.group("stress_history");
  const auto hid = sh.read<std::int64_t>("id").data;
  const auto hd = sh.read<double>("diameter").data, hq = sh.read<double>("q_max").data;
  EXPECT_EQ(static_cast<std::int64_t>(hid.size()), root.group("consolidation").attr_int64("particles"));
  std::map<std::int64_t, double> crushed_at;
  const h5::Group ce = root.group("crush_events");
  const auto parent = ce.read<std::int64_t>("parent_id").data;
  const auto gen = ce.read<std::int32_t>("generation").data;
  const auto q = ce.read<double>("q").data;
  for (std::size_t k = 0; k < parent.size(); ++k)
    if (gen[k] == 0) crushed_at[parent[k]] = q[k];
  out.originals = hid.size();
  for (std::size_t k = 0; k < hid.size(); ++k) {
    if (k > 0) EXPECT_LT(hid[k - 1], hid[k]);
    const double q_lim = particle_strength(lc.cfg.crushing.strength, lc.cfg.crushing.seed, hid[k], hd[k]);
    const auto c = crushed_at.find(hid[k]);
    if (c != crushed_at.end()) {
      ++out.crushed;
      EXPECT_EQ(hq[k], c->second) << "original " << hid[k];
      EXPECT_GE(hq[k], q_lim) << "original " << hid[k];
    } else if (hd[k] > lc.cfg.crushing.d_lim) {
      ++out.survivors;
      EXPECT_LT(hq[k], q_lim) << "original " << hid[k];
      EXPECT_GT(hq[k], 0.0) << "original " << hid[k];
    }
  }
  EXPECT_EQ(out.crushed, crushed_at.size());  // only originals recorded at the start crushed
  std::printf("[measured] stress history: %zu originals, %zu crushed at their largest stress, %zu below their "
              "strength\n", out.originals, out.crushed, out.survivors);
  return out;
}

}  // namespace

TEST(ShearRun, ServoHoldsStressAndNoParticleIsLost) {
  const Dir d("run_servo");
  const std::string res = d / "result.h5";
  ASSERT_EQ(run_crushbox("shear '" + source("config/test/smoke.yaml") + "' --state '" + fixture("state.h5") + "' -o '" +
                         res + "' --threads 2",
                     d / "log"),
            0)
      << read_bytes(d / "log");
  h5::File f = h5::File::open(res);
  const h5::Group& root = f.root();
  EXPECT_EQ(root.attr_string("format"), "crushbox.shear_result");
  const h5::Group sv = root.group("servo");
  const double mean_abs = sv.attr_double("mean_abs_deviation"), max_abs = sv.attr_double("max_abs_deviation");
  std::printf("[measured] servo during shear: mean |dev| %.3f %%, mean dev %.3f %%, max |dev| %.2f %%\n",
              100 * mean_abs, 100 * sv.attr_double("mean_deviation"), 100 * max_abs);
  EXPECT_LT(mean_abs, 0.01);
  expect_nobody_left_the_box(root, 0.0005);
  // three snapshots with contacts, and provenance
  const h5::Group snaps = root.group("snapshots");
  ASSERT_EQ(snaps.attr_int64("count"), 3);
  EXPECT_GT(snaps.group("001").group("contacts").read<double>("fn").data.size(), 100u);
  // an unbreakable run records every original's stress history too
  const h5::Group sh = root.group("stress_history");
  const auto q = sh.read<double>("q_max").data;
  ASSERT_EQ(static_cast<std::int64_t>(q.size()), root.group("consolidation").attr_int64("particles"));
  EXPECT_EQ(sh.attr_int64("first_step"), snaps.group("000").attr_int64("step") - 1);
  std::size_t loaded = 0;
  for (double x : q) loaded += x > 0.0 && std::isfinite(x);
  EXPECT_GT(loaded, q.size() * 9 / 10);
  ASSERT_TRUE(root.has("provenance"));
  const h5::Group p = root.group("provenance");
  EXPECT_NE(p.attr_string("command_line").find("shear"), std::string::npos);
  EXPECT_EQ(p.attr_int64("threads"), 2);
  EXPECT_FALSE(p.attr_string("start_utc").empty());
}

TEST(ShearRun, KilledAndResumedEqualsUninterrupted) {
  const Dir d("run_resume");
  const std::string cfg = source("config/test/smoke_resume.yaml"), state = fixture("state.h5");
  const std::string ref = d / "reference.h5", res = d / "resumed.h5";
  ASSERT_EQ(run_crushbox("shear '" + cfg + "' --state '" + state + "' -o '" + ref + "' --threads 2 --no-provenance",
                     d / "ref.log"),
            0)
      << read_bytes(d / "ref.log");

  // Start the same run on one thread and kill it after a few checkpoints.
  kill_after_checkpoint(d, cfg, state, res, std::chrono::milliseconds(1500));
  if (HasFatalFailure()) return;
  const std::string ckpt = res + ".ckpt.h5";

  ASSERT_EQ(run_crushbox("shear '" + cfg + "' --state '" + state + "' -o '" + res + "' --threads 1 --no-provenance --resume",
                     d / "resume.log"),
            0)
      << read_bytes(d / "resume.log");
  const std::string log = read_bytes(d / "resume.log");
  EXPECT_NE(log.find("resuming from"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(ckpt));
  const std::string a = read_bytes(ref), b = read_bytes(res);
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == b) << "resumed result differs from the uninterrupted run (" << a.size() << " vs " << b.size()
                      << " bytes)";

  // The run crushes (the config's weak particles): balances and energy bookkeeping.
  h5::File f = h5::File::open(ref);
  const h5::Group c = f.root().group("crushing");
  const std::int64_t events = c.attr_int64("events");
  EXPECT_GT(events, 10);
  const double m0 = c.attr_double("mass_initial"), m1 = c.attr_double("mass_final");
  const double v0 = c.attr_double("volume_initial"), v1 = c.attr_double("volume_final");
  const double missing = c.attr_double("missing_volume");
  std::printf("[measured] crush events %lld, mass balance %.3e, volume balance (incl. growing) %.3e, "
              "growing %lld\n", static_cast<long long>(events), m1 / m0 - 1.0, (v1 + missing) / v0 - 1.0,
              static_cast<long long>(c.attr_int64("growing_children")));
  EXPECT_NEAR(m1 / m0, 1.0, 1e-12);
  EXPECT_NEAR((v1 + missing) / v0, 1.0, 1e-12);
  std::printf("[measured] wall work %.3e J, growth work %.3e J, kinetic energy injected: total %.3e J, max %.3e J, "
              "largest overlap/r %.3e\n", c.attr_double("wall_work"), c.attr_double("growth_work_total"),
              c.attr_double("kinetic_energy_injected_total"), c.attr_double("kinetic_energy_injected_max"),
              c.attr_double("max_overlap_ratio"));
  const auto ev = f.root().group("crush_events").read<std::int64_t>("child_ids");
  EXPECT_EQ(static_cast<std::int64_t>(ev.rows()), events);

  // every original of this weak specimen crushes; each at its largest stress
  const HistoryCheck h = check_stress_history(f.root(), cfg);
  EXPECT_GT(h.crushed, 10u);
}

// The smoke specimen at q0 = 5.5 MPa: some originals crush, most survive the 0.2 mm.
TEST(ShearRun, AnOriginalCrushesExactlyWhenItsLargestStressReachesItsStrength) {
  const Dir d("run_history");
  std::string text = read_bytes(source("config/test/smoke_resume.yaml"));
  const auto at = text.find("q0_MPa: 1.5");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "q0_MPa: 5.5");
  const std::string cfg = d / "strong.yaml", res = d / "result.h5";
  std::ofstream(cfg) << text;
  ASSERT_EQ(run_crushbox("shear '" + cfg + "' --state '" + fixture("state.h5") + "' -o '" + res + "' --threads 2 --no-provenance",
                         d / "log"),
            0)
      << read_bytes(d / "log");
  h5::File f = h5::File::open(res);
  const HistoryCheck h = check_stress_history(f.root(), cfg);
  EXPECT_GT(h.crushed, 10u);
  EXPECT_GT(h.survivors, h.originals / 2);

  // Against the stresses rebuilt from each snapshot's contacts, σ = (1/V)·Σ sym((x_c − x)⊗F)
  // with F on i = −fn·n + ft: the largest stress is at least each snapshot's (to the lever
  // arms' drift in one step), and above the last one's for many survivors: a maximum, not
  // the latest value.
  const h5::Group sh = f.root().group("stress_history");
  const auto hid = sh.read<std::int64_t>("id").data;
  const auto hq = sh.read<double>("q_max").data;
  std::map<std::int64_t, double> q_max;
  for (std::size_t k = 0; k < hid.size(); ++k) q_max[hid[k]] = hq[k];
  std::size_t compared = 0, above_last = 0;
  for (const char* name : {"001", "002"}) {
    const h5::Group snap = f.root().group("snapshots").group(name);
    const h5::Group pg = snap.group("particles"), cg = snap.group("contacts");
    const auto pid = pg.read<std::int64_t>("id").data;
    const auto x = pg.read<double>("x"), r = pg.read<double>("r");
    std::map<std::int64_t, std::size_t> row;
    for (std::size_t k = 0; k < pid.size(); ++k) row[pid[k]] = k;
    std::vector<Mat3> sum(pid.size(), Mat3::Zero());
    const auto ci = cg.read<std::int64_t>("id_i").data, cj = cg.read<std::int64_t>("id_j").data;
    const auto fn = cg.read<double>("fn").data;
    const auto n = cg.read<double>("normal"), ft = cg.read<double>("ft"), pt = cg.read<double>("point");
    for (std::size_t c = 0; c < ci.size(); ++c) {
      const Vec3 F = -fn[c] * Vec3(n(c, 0), n(c, 1), n(c, 2)) + Vec3(ft(c, 0), ft(c, 1), ft(c, 2));
      const Vec3 xc(pt(c, 0), pt(c, 1), pt(c, 2));
      auto add = [&](std::int64_t id, const Vec3& f_on) {
        const std::size_t k = row.at(id);
        sum[k] += (xc - Vec3(x(k, 0), x(k, 1), x(k, 2))) * f_on.transpose();
      };
      add(ci[c], F);
      if (cj[c] >= 0) add(cj[c], -F);
    }
    for (std::size_t k = 0; k < pid.size(); ++k) {
      const auto it = q_max.find(pid[k]);
      if (it == q_max.end()) continue;  // a child
      const Mat3 m = 0.5 * (sum[k] + sum[k].transpose()) / (4.0 / 3.0 * M_PI * std::pow(r.data[k], 3));
      const double q = octahedral_shear_stress(Sym3{m(0, 0), m(1, 1), m(2, 2), m(1, 2), m(0, 2), m(0, 1)});
      ++compared;
      EXPECT_GE(it->second, q * (1.0 - 1e-4)) << "original " << pid[k] << " at snapshot " << name;
      if (std::string(name) == "002" && it->second > 1.01 * q) ++above_last;
    }
  }
  std::printf("[measured] %zu snapshot stresses compared, %zu survivors' largest stress > 1.01 x the last\n",
              compared, above_last);
  EXPECT_GT(above_last, h.survivors / 4);
}

// The smoke specimen, prepared at the paper's stiffness, sheared at a tenth of it (docs/shear.md,
// "Softening a prepared specimen"). Every spring keeps its deformation, so the first step's
// axial stress is a tenth of the stiff run's; the servo then restores the target; the step is
// sqrt(10) times the state's, the result records the scale the specimen was prepared at, and a
// killed and resumed softened run gives the same bytes.
TEST(ShearRun, SofteningThePreparedSpecimenKeepsItsSprings) {
  const Dir d("run_soften");
  std::string smoke = read_bytes(source("config/test/smoke.yaml"));
  const std::string shear = "displacement_mm: 0.5", shorter = "displacement_mm: 0.3";
  ASSERT_NE(smoke.find(shear), std::string::npos);
  smoke.replace(smoke.find(shear), shear.size(), shorter);
  const std::string snaps = "snapshots_mm: [0, 0.25, 0.5]";
  ASSERT_NE(smoke.find(snaps), std::string::npos);
  smoke.replace(smoke.find(snaps), snaps.size(), "snapshots_mm: [0, 0.1]");
  const std::string every = "series_every_mm: 0.05";
  ASSERT_NE(smoke.find(every), std::string::npos);
  smoke.replace(smoke.find(every), every.size(), "series_every_mm: 0.01");
  std::ofstream(d / "stiff.yaml") << smoke;
  const std::string rebuild = "rebuild_every_steps: 2000";
  ASSERT_NE(smoke.find(rebuild), std::string::npos);
  smoke.replace(smoke.find(rebuild), rebuild.size(), rebuild + "\n  checkpoint_interval_s: 0");
  std::ofstream(d / "soft.yaml") << smoke << "contact: {stiffness_scale: 0.1}\n";
  for (const char* run : {"stiff", "soft"})
    ASSERT_EQ(run_crushbox("shear '" + (d / (std::string(run) + ".yaml")) + "' --state '" + fixture("state.h5") +
                           "' -o '" + (d / (std::string(run) + ".h5")) + "' --threads 1 --no-provenance",
                       d / (std::string(run) + ".log")),
              0)
        << read_bytes(d / (std::string(run) + ".log"));
  h5::File fs_ = h5::File::open(d / "stiff.h5"), fw = h5::File::open(d / "soft.h5");
  const h5::Group& stiff = fs_.root();
  const h5::Group& soft = fw.root();
  EXPECT_NEAR(soft.attr_double("dt") / stiff.attr_double("dt"), std::sqrt(10.0), 1e-12);
  EXPECT_EQ(soft.attr_double("prepared_stiffness_scale"), 1.0);
  EXPECT_EQ(stiff.attr_double("prepared_stiffness_scale"), 1.0);
  const auto s_stiff = stiff.group("series").read<double>("axial_stress").data;
  const auto s_soft = soft.group("series").read<double>("axial_stress").data;
  const double target = stiff.group("servo").attr_double("target_axial_stress");
  std::printf("[measured] first-step axial stress: stiff %.4f, soft %.4f of the target; soft at the end %.4f\n",
              s_stiff.front() / target, s_soft.front() / target, s_soft.back() / target);
  EXPECT_NEAR(s_stiff.front() / target, 1.0, 0.05);
  EXPECT_NEAR(s_soft.front() / s_stiff.front(), 0.1, 0.005);
  EXPECT_NEAR(s_soft.back() / target, 1.0, 0.05);
  // ... and so are the shear springs and the rolling springs of every contact (snapshot at u = 0)
  auto sum_norm = [](const h5::Group& root, const char* what) {
    const auto v = root.group("snapshots/000/contacts").read<double>(what);
    double sum = 0.0;
    for (std::size_t k = 0; k < v.rows(); ++k) sum += std::hypot(v(k, 0), v(k, 1), v(k, 2));
    return sum;
  };
  for (const char* what : {"ft", "moment"}) {
    std::printf("[measured] snapshot at u = 0: sum |%s| soft / stiff %.5f\n", what, sum_norm(soft, what) / sum_norm(stiff, what));
    EXPECT_NEAR(sum_norm(soft, what) / sum_norm(stiff, what), 0.1, 0.005) << what;
  }
  expect_nobody_left_the_box(soft, 0.0003);
  EXPECT_NE(read_bytes(d / "soft.log").find("softening the state's contacts from stiffness_scale 1 to 0.1"),
            std::string::npos)
      << read_bytes(d / "soft.log");

  // Killed after a checkpoint and resumed (the checkpoint holds the softened springs and step,
  // the state file the prepared scale): the bytes of the uninterrupted run.
  const std::string res = d / "resumed.h5";
  kill_after_checkpoint(d, d / "soft.yaml", fixture("state.h5"), res, std::chrono::milliseconds(0));
  if (HasFatalFailure()) return;
  ASSERT_EQ(run_crushbox("shear '" + (d / "soft.yaml") + "' --state '" + fixture("state.h5") + "' -o '" + res +
                         "' --threads 2 --no-provenance --resume",
                     d / "resume.log"),
            0)
      << read_bytes(d / "resume.log");
  EXPECT_NE(read_bytes(d / "resume.log").find("resuming from"), std::string::npos) << read_bytes(d / "resume.log");
  EXPECT_TRUE(read_bytes(d / "soft.h5") == read_bytes(res)) << "the resumed softened run differs from the uninterrupted one";
}

TEST(ShearRun, StateFromAnotherConsolidationIsRefused) {
  const Dir d("run_mismatch");
  std::ofstream(d / "other.yaml") << "seed: 7\naxial_stress_kPa: 300\nbox:\n  width_mm: 44\n  height_mm: 28\n"
                                     "shear:\n  displacement_mm: 0.5\n";
  EXPECT_EQ(run_crushbox("shear '" + (d / "other.yaml") + "' --state '" + fixture("state.h5") + "' -o '" +
                         (d / "r.h5") + "'",
                     d / "log"),
            2);
  const std::string log = read_bytes(d / "log");
  EXPECT_NE(log.find("axial_stress_kPa: differs from the value the state file"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(d / "r.h5"));
}

// A run that becomes unstable stops with a message naming the check, exit status 1, no
// output file, and the last good state kept for diagnosis. The trigger is the speed check
// with a limit (5 mm/s) that the specimen's free fall under gravity passes after some
// thousands of steps of preparation: the same code path as a real blow-up, on a known cause.
// The platen comes down at 1 mm/s, so that its kick (twice its speed) stays below the limit.
TEST(ShearRun, UnstableRunStopsAndKeepsTheLastGoodState) {
  const Dir d("run_unstable");
  const double limit = 0.005;   // [m/s]
  const long long rebuild = 2000;  // run.rebuild_every_steps: the checks and last good states
  std::ofstream(d / "fall.yaml") << "seed: 7\naxial_stress_kPa: 150\nbox:\n  width_mm: 44\n  height_mm: 28\n"
                                    "compression:\n  platen_velocity_mm_s: 1\nrun:\n  rebuild_every_steps: "
                                 << rebuild << "\n  instability_speed_m_s: " << limit << "\n";
  const std::string out = d / "state.h5", kept = out + ".lastgood.h5";
  EXPECT_EQ(run_crushbox("prepare '" + (d / "fall.yaml") + "' -o '" + out + "' --threads 1", d / "log"), 1);
  const std::string log = read_bytes(d / "log");
  EXPECT_NE(log.find("became unstable at step"), std::string::npos) << log;
  EXPECT_NE(log.find("above run.instability_speed_m_s"), std::string::npos) << log;
  EXPECT_NE(log.find("compress"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(kept)) << log;
  EXPECT_NE(log.find(kept), std::string::npos) << log;

  // The kept state is a good one: taken at a rebuild step before the failing step, every
  // particle still below the limit.
  const auto at = [&](const std::string& key) {
    const auto p = log.find(key);
    return p == std::string::npos ? -1LL : std::stoll(log.substr(p + key.size()));
  };
  const long long failed = at("became unstable at step "), good = at("the last good state (step ");
  ASSERT_GT(good, 0) << log;
  EXPECT_LT(good, failed);
  EXPECT_EQ(good % rebuild, 0);
  h5::File f = h5::File::open(kept);
  EXPECT_EQ(f.root().attr_string("format"), "crushbox.shear_state");
  const auto v = f.root().group("state").group("particles").read<double>("v");
  double vmax = 0.0;
  for (std::size_t k = 0; k < v.rows(); ++k) vmax = std::max(vmax, std::hypot(v(k, 0), v(k, 1), v(k, 2)));
  std::printf("[measured] speed check tripped at step %lld; last good state at step %lld, fastest particle %.4f m/s\n",
              failed, good, vmax);
  EXPECT_GT(vmax, 0.0);
  EXPECT_LE(vmax, limit);

  // And it trips when the analytic fall says: local damping takes α of the gravity force of
  // a free particle, so v = (1 − α)·g·t, and the check runs at least at every rebuild.
  const nlohmann::json cfg = nlohmann::json::parse(f.root().attr_string("config"));
  const double alpha = cfg["dynamics"]["local_damping"].get<double>(), g = cfg["dynamics"]["gravity_m_s2"].get<double>();
  const double dt = f.root().group("state").attr_double("dt");
  const double expected = limit / ((1.0 - alpha) * g * dt);
  std::printf("[measured] free fall reaches the limit at step %.0f (analytic), tripped at %lld\n", expected, failed);
  EXPECT_GE(static_cast<double>(failed), expected - 1.0);
  EXPECT_LE(static_cast<double>(failed), expected + static_cast<double>(rebuild));
}

// Containment at the paper's largest displacement, 20 % of the width (8.8 mm for this 44 mm
// box), sheared at 500 mm/s (fast, but 1 m/s throws particles at 10 m/s: the instability
// check stops such a run).
TEST(ShearRun, NoParticleLeavesTheBoxAtTwentyPercentOfTheWidth) {
  const Dir d("run_far");
  const double width_mm = 44.0, displacement_mm = 0.2 * width_mm;  // 20 % of the width
  std::ofstream(d / "far.yaml") << "seed: 7\naxial_stress_kPa: 150\nbox:\n  width_mm: " << width_mm
                                << "\n  height_mm: 28\nrun:\n  rebuild_every_steps: 2000\nshear:\n  displacement_mm: "
                                << displacement_mm << "\n  velocity_mm_s: 500\noutput:\n  series_every_mm: 0.2\n"
                                   "  snapshots_mm: [0, " << displacement_mm / 2 << ", " << displacement_mm << "]\n";
  const std::string res = d / "result.h5";
  ASSERT_EQ(run_crushbox("shear '" + (d / "far.yaml") + "' --state '" + fixture("state.h5") + "' -o '" + res +
                         "' --threads 2",
                     d / "log"),
            0)
      << read_bytes(d / "log");
  h5::File f = h5::File::open(res);
  expect_nobody_left_the_box(f.root(), displacement_mm * 1e-3);
}
