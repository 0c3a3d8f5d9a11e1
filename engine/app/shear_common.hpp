// Shared by `crushbox prepare` and `crushbox shear` (docs/shear.md).
#pragma once
#include <omp.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "commands.hpp"
#include "crushbox/io/build_info.hpp"
#include "crushbox/run/shear_run.hpp"

namespace crushbox::app {

struct ShearCmdArgs {
  std::string config, state, out;
  int threads = 0;
  bool resume = false, no_provenance = false;
};

// Loads the config, checks the paths, runs `body`; maps errors to exit statuses:
// 2 bad input (nothing written), 1 failed run.
template <class Body>
int run_shear_command(const char* name, const ShearCmdArgs& a, Body body) {
  LoadedShearConfig cfg;
  try {
    cfg = load_shear_config(a.config);
  } catch (const ConfigError& e) {
    std::cerr << "crushbox " << name << ": " << e.what() << "\n";
    return 2;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path parent = fs::absolute(fs::path(a.out)).parent_path();
  if (!fs::is_directory(parent, ec)) {
    std::cerr << "crushbox " << name << ": " << a.out << ": output directory " << parent << " does not exist\n";
    return 2;
  }
  if (fs::is_directory(a.out, ec)) {
    std::cerr << "crushbox " << name << ": " << a.out << ": is a directory\n";
    return 2;
  }
  if (!a.state.empty() && !fs::is_regular_file(a.state, ec)) {
    std::cerr << "crushbox " << name << ": " << a.state << ": no such state file\n";
    return 2;
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);
  run::ShearRunOptions opt;
  opt.config_path = a.config;
  opt.state_path = a.state;
  opt.out_path = a.out;
  opt.resume = a.resume;
  opt.provenance.enabled = !a.no_provenance;
  opt.provenance.command_line = command_line();
  opt.provenance.start_utc = utc_now();
  opt.provenance.threads = omp_get_max_threads();
  try {
    body(cfg, opt);
  } catch (const ConfigError& e) {
    std::cerr << "crushbox " << name << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "\ncrushbox " << name << ": run failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

inline void add_shear_common_options(CLI::App* sub, ShearCmdArgs& a) {
  sub->add_option("config", a.config, "run config (YAML, docs/shear.md)")->required();
  sub->add_option("-o,--output", a.out, "output HDF5 file (written atomically)")->required();
  sub->add_option("--threads", a.threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--resume", a.resume, "continue from OUT.ckpt.h5 if a killed run left one");
  sub->add_flag("--no-provenance", a.no_provenance,
                "leave out /provenance (times, command line, threads), for byte-for-byte comparisons");
}

}  // namespace crushbox::app
