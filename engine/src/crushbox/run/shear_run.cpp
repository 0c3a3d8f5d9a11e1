#include "crushbox/run/shear_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <initializer_list>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "crushbox/io/build_info.hpp"
#include "crushbox/io/hdf5.hpp"

namespace crushbox::run {

using json = nlohmann::ordered_json;
using namespace crushbox::shear;
using Clock = std::chrono::steady_clock;

std::string checkpoint_path(const std::string& out_path) { return out_path + ".ckpt.h5"; }

namespace {

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string hms(double s) {
  if (!std::isfinite(s) || s < 0) return "--:--:--";
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

// Progress on stderr: a bar redrawn in place on a terminal, a line every few percent in a log.
class Progress {
 public:
  explicit Progress(double every_percent) : tty_(isatty(STDERR_FILENO)), every_(every_percent) {}
  void update(const Apparatus& a, double fraction, const std::string& extra, bool force = false) {
    const auto now = Clock::now();
    const std::int64_t step = a.sim.step_count();
    fraction = std::clamp(fraction, 0.0, 1.0);
    // Each stage counts its own fraction from 0: a log gets its lines again from the start.
    if (static_cast<int>(a.stage) != stage_) {
      stage_ = static_cast<int>(a.stage);
      started_ = false;
      next_percent_ = 0.0;
    }
    // The time left is extrapolated from this process's progress only: a resumed run
    // starts at fraction frac0_ > 0, not at 0.
    if (!started_) { t0_ = last_ = now; last_step_ = step; frac0_ = fraction; started_ = true; }
    const double dt_wall = std::chrono::duration<double>(now - last_).count();
    const bool due = tty_ ? dt_wall >= 0.5 : fraction * 100.0 >= next_percent_;
    if (!due && !force) return;
    if (dt_wall > 0) rate_ = static_cast<double>(step - last_step_) / dt_wall;
    last_ = now;
    last_step_ = step;
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    const double eta = fraction > 0 && fraction > frac0_ ? elapsed * (1.0 - fraction) / (fraction - frac0_) : NAN;
    std::int64_t crushed = 0;
    for (int g = 0; g < 4; ++g) crushed += a.crush[g];
    char line[512];
    std::snprintf(line, sizeof line, "%-11s %5.1f%%  u=%6.3f mm  N=%lld  crush=%lld  %.0f steps/s  left %s%s",
                  stage_name(a.stage), 100.0 * fraction, 1e3 * a.displacement(),
                  static_cast<long long>(a.sim.particles.size()), static_cast<long long>(crushed), rate_,
                  hms(eta).c_str(), extra.c_str());
    if (tty_) {
      const int width = 24, filled = static_cast<int>(fraction * width);
      std::string bar(filled, '#');
      bar += std::string(width - filled, '.');
      std::fprintf(stderr, "\r[%s] %s\033[K", bar.c_str(), line);
    } else {
      std::fprintf(stderr, "%s\n", line);
      while (next_percent_ <= fraction * 100.0) next_percent_ += every_;
    }
    std::fflush(stderr);
  }
  void end() {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  bool tty_;
  double every_, next_percent_ = 0.0, rate_ = 0.0, frac0_ = 0.0;
  bool started_ = false;
  int stage_ = -1;
  Clock::time_point t0_, last_;
  std::int64_t last_step_ = 0;
};

void save_state_file(const std::string& path, const Apparatus& a, const json& config,
                     const std::vector<Simulation::HistoryEntry>& hist, const ShearProvenance* prov) {
  h5::File f = h5::File::create(path);
  write_shear_state(f.root(), a, config, hist);
  if (prov) write_provenance(f.root(), *prov, utc_now());
  f.commit();
}

// The loop shared by both stages: forced rebuilds every rebuild_every steps (the only
// steps at which a checkpoint is taken, so that checkpoints never change the trajectory),
// instability checks, the last good state and progress.
class Runner {
 public:
  // The state the run starts from is the last good one until a forced rebuild gives a later one.
  Runner(Apparatus& a, const json& config, const ShearRunOptions& opt)
      : a_(a), config_(config), opt_(opt), progress_(a.cfg.progress_percent), last_ckpt_(Clock::now()),
        last_good_(std::make_unique<Apparatus>(a)), last_good_hist_(a.sim.history()) {}

  // After every step: `recorded` if the step kept contact records.
  void after_step(bool recorded, double fraction, const std::string& extra) {
    Simulation& sim = a_.sim;
    if (recorded) {
      const std::string why = a_.instability();
      if (!why.empty()) fail_unstable(why);
    }
    const bool stage_end = a_.stage == Stage::consolidated || a_.stage == Stage::done;
    if (sim.step_count() % a_.cfg.rebuild_every == 0 || stage_end) {
      const std::string why = a_.instability();
      if (!why.empty()) fail_unstable(why);
      sim.begin_particle_change();  // archive history and force a rebuild: a checkpoint opportunity
      last_good_ = std::make_unique<Apparatus>(a_);
      last_good_hist_ = sim.history();
      if (!stage_end && seconds_since(last_ckpt_) >= a_.cfg.checkpoint_interval) {
        save_state_file(checkpoint_path(opt_.out_path), a_, config_, last_good_hist_, nullptr);
        last_ckpt_ = Clock::now();
      }
    }
    if ((sim.step_count() & 63) == 0 || stage_end) progress_.update(a_, fraction, extra, stage_end);
  }
  Progress& progress() { return progress_; }
  [[noreturn]] void fail(const std::string& why) {
    progress_.end();
    std::string kept;
    if (last_good_) {
      const std::string p = opt_.out_path + ".lastgood.h5";
      save_state_file(p, *last_good_, config_, last_good_hist_, &opt_.provenance);
      kept = "; the last good state (step " + std::to_string(last_good_->sim.step_count()) + ") is in " + p;
    }
    throw RunFailure(why + kept);
  }

 private:
  [[noreturn]] void fail_unstable(const std::string& why) {
    fail("the run became unstable at step " + std::to_string(a_.sim.step_count()) + " (" + stage_name(a_.stage) +
         ", u = " + std::to_string(1e3 * a_.displacement()) + " mm): " + why);
  }
  Apparatus& a_;
  const json& config_;
  const ShearRunOptions& opt_;
  Progress progress_;
  Clock::time_point last_ckpt_;
  std::unique_ptr<Apparatus> last_good_;
  std::vector<Simulation::HistoryEntry> last_good_hist_;
};

// A checkpoint to resume from, if asked and present: it must be one of this command
// (`stages`: the stages its checkpoints are taken in) and of this config.
bool try_resume(const LoadedShearConfig& cfg, const ShearRunOptions& opt, Apparatus& a, const char* command,
                std::initializer_list<Stage> stages) {
  if (!opt.resume) return false;
  const std::string ck = checkpoint_path(opt.out_path);
  if (!std::filesystem::exists(ck)) {
    std::cerr << "crushbox: no checkpoint " << ck << ": starting from the beginning\n";
    return false;
  }
  const Stage stage = read_state_stage(ck);
  if (std::find(stages.begin(), stages.end(), stage) == stages.end())
    throw StateError(ck + ": a checkpoint of stage " + stage_name(stage) + ", which `crushbox " + command +
                     "` does not run: it cannot resume from it (remove it, or give this run another -o)");
  const json saved = read_state_config(ck);
  const ConfigDifference d = first_difference(saved, cfg.resolved);
  if (!d.key.empty())
    throw ConfigError(opt.config_path + ": " + d.key + ": " + value_text(d.a) + " in the checkpoint " + ck + ", " +
                      value_text(d.b) + " in the config (resume with the config the run was started with)");
  read_shear_state(ck, a);
  std::cerr << "crushbox: resuming from " << ck << " at step " << a.sim.step_count() << " (" << stage_name(a.stage)
            << ")\n";
  return true;
}

}  // namespace

void run_prepare(const LoadedShearConfig& lc, const ShearRunOptions& opt) {
  Apparatus a(lc.cfg);
  if (!try_resume(lc, opt, a, "prepare", {Stage::compress, Stage::consolidate})) {
    try {
      a.generate_specimen();
    } catch (const std::runtime_error& e) {
      throw RunFailure(e.what());
    }
    std::cerr << "crushbox prepare: " << a.sim.particles.size() << " particles, dt = " << a.sim.params.dt
              << " s, loose height " << 1e3 * a.loose_height() << " mm\n";
  }
  Runner run(a, lc.resolved, opt);
  const ShearConfig& c = a.cfg;
  Simulation& sim = a.sim;
  const double h_loose = a.loose_height();
  double ufr = NAN;
  while (a.stage == Stage::compress || a.stage == Stage::consolidate) {
    const bool probe = (sim.step_count() + 1) % c.check_every == 0;
    a.advance(probe);
    if (probe) {
      const SeriesRow row = a.measure();
      a.prepare_series.push_back(row);
      ufr = row.unbalanced_force_ratio;
      if (a.stage == Stage::consolidate) {
        const bool stress_ok = std::abs(row.axial_stress - c.axial_stress) <= c.stress_tolerance * c.axial_stress;
        if (row.unbalanced_force_ratio < c.ufr_target && stress_ok) a.finish_consolidation(row);
        else if (sim.step_count() - a.stage_start_step >= c.consolidation_max_steps)
          run.fail("consolidation did not converge in consolidation.max_steps = " +
                   std::to_string(c.consolidation_max_steps) + " steps: unbalanced-force ratio " +
                   std::to_string(row.unbalanced_force_ratio) + " (target " + std::to_string(c.ufr_target) +
                   "), axial stress " +
                   std::to_string(row.axial_stress * 1e-3) + " kPa (target " + std::to_string(c.axial_stress * 1e-3) +
                   ")");
      }
    }
    double frac = 0.0;
    std::string extra;
    if (a.stage == Stage::compress) {
      frac = (h_loose - a.height()) / std::max(1e-12, h_loose - c.box_height);
    } else {
      frac = static_cast<double>(sim.step_count() - a.stage_start_step) / static_cast<double>(c.consolidation_max_steps);
      if (std::isfinite(ufr)) {
        char b[64];
        std::snprintf(b, sizeof b, "  ufr=%.2e", ufr);
        extra = b;
      }
    }
    run.after_step(probe, a.stage == Stage::consolidated ? 1.0 : frac, extra);
  }
  run.progress().end();
  save_state_file(opt.out_path, a, lc.resolved, sim.history(), &opt.provenance);
  std::error_code ec;
  std::filesystem::remove(checkpoint_path(opt.out_path), ec);
  const ConsolidationSummary& s = a.consolidation;
  std::cerr << "crushbox prepare: consolidated after " << s.steps << " steps (" << s.time << " s simulated): porosity "
            << s.porosity << ", coordination " << s.coordination << ", ufr " << s.ufr << ", axial stress "
            << s.sigma_axial * 1e-3 << " kPa\n";
  if (a.compression_end_height > a.cfg.box_height)
    std::cerr << "crushbox prepare: note: the packing jammed above the box height, so compression ended at "
              << a.compression_end_height * 1e3 << " mm (H = " << a.cfg.box_height * 1e3
              << " mm, compression.jam_stress_factor); the porosity is above its target\n";
}

void run_shear(const LoadedShearConfig& lc, const ShearRunOptions& opt) {
  Apparatus a(lc.cfg);
  // The consolidated state must come from the same specimen and consolidation settings.
  const json state_cfg = read_state_config(opt.state_path);
  const std::string key = prepare_mismatch(state_cfg, lc.resolved);
  if (!key.empty())
    throw ConfigError(opt.config_path + ": " + key + ": differs from the value the state file " + opt.state_path +
                      " was prepared with");
  const double prepared = state_cfg.contains("contact") && state_cfg["contact"].contains("stiffness_scale")
                              ? state_cfg["contact"]["stiffness_scale"].get<double>()
                              : 1.0;
  const bool resumed = try_resume(lc, opt, a, "shear", {Stage::shear});
  if (!resumed) {
    read_shear_state(opt.state_path, a);
    if (a.stage != Stage::consolidated)
      throw ConfigError(opt.state_path + ": not a consolidated state (stage " + stage_name(a.stage) + ")");
    try {
      a.soften_prepared_contacts(prepared);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(opt.config_path + ": " + e.what() + " (state file " + opt.state_path + ")");
    }
    if (prepared != lc.cfg.stiffness_scale)
      std::cerr << "crushbox shear: softening the state's contacts from stiffness_scale " << prepared << " to "
                << lc.cfg.stiffness_scale << " (dt " << a.sim.params.dt << " s)\n";
  }
  a.prepared_stiffness_scale = prepared;  // a checkpoint does not carry it: the state's config does
  const double flap = 2.0 * a.sim.walls[kFlapUpper].half_u;
  if (flap < lc.cfg.shear_displacement + lc.cfg.max_diameter() - 1e-12)
    throw ConfigError(opt.config_path + ": shear.displacement_mm: the state's flaps (" + std::to_string(flap * 1e3) +
                      " mm) do not cover this displacement plus a particle; prepare with this config");
  if (!resumed) a.begin_shear();
  Runner run(a, lc.resolved, opt);
  Simulation& sim = a.sim;
  const std::int64_t total = a.shear_steps_total();
  const std::vector<std::int64_t> rows = a.shear_series_steps(), snaps = a.snapshot_steps();
  const std::int64_t check = a.cfg.check_every;
  while (a.stage == Stage::shear) {
    const std::int64_t j = sim.step_count() + 1 - a.shear_start_step;
    const bool series = j == 1 || j == total || std::binary_search(rows.begin(), rows.end(), j);
    const bool snap = a.snapshots.size() < snaps.size() && snaps[a.snapshots.size()] == j;
    const bool probe = series || snap || j % check == 0;
    a.advance(probe);
    if (probe) {
      const SeriesRow row = a.measure();
      if (series) a.shear_series.push_back(row);
      while (a.snapshots.size() < snaps.size() && snaps[a.snapshots.size()] == j)
        a.snapshots.push_back(a.snapshot(a.cfg.snapshots[a.snapshots.size()]));
    }
    if (j >= total) a.stage = Stage::done;
    run.after_step(probe, static_cast<double>(j) / static_cast<double>(total), "");
  }
  run.progress().end();
  h5::File f = h5::File::create(opt.out_path);
  write_shear_result(f.root(), a, lc.resolved);
  write_provenance(f.root(), opt.provenance, utc_now());
  f.commit();
  std::error_code ec;
  std::filesystem::remove(checkpoint_path(opt.out_path), ec);
  double peak = 0.0;
  for (const SeriesRow& r : a.shear_series) peak = std::max(peak, r.shear_stress_nominal / lc.cfg.axial_stress);
  std::cerr << "crushbox shear: " << total << " steps, u = " << 1e3 * a.displacement() << " mm, peak tau/sigma "
            << peak << ", servo mean |dev| " << 100.0 * a.servo.mean_abs() << " %, max " << 100.0 * a.servo.max_abs
            << " %, local damping work " << (a.wall_work != 0.0 ? -100.0 * a.damping_work / a.wall_work : 0.0)
            << " % of the wall work, " << a.sim.rebuild_count() << " neighbour-list rebuilds\n";
}

}  // namespace crushbox::run
