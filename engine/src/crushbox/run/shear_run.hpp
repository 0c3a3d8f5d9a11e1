// The two stages of the direct shear test as runs with checkpoints, progress and
// instability checks (docs/shear.md): `prepare` (specimen, compression, consolidation →
// state file) and `shear` (state file → result file). The driver layer: it steps the
// apparatus (shear/) and hands what it holds to the file formats (io/) to store.
#pragma once
#include <stdexcept>
#include <string>

#include "crushbox/io/shear_config.hpp"
#include "crushbox/io/shear_state.hpp"

namespace crushbox::run {

// A failure of the run itself (instability, consolidation not reached): exit status 1.
class RunFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ShearRunOptions {
  std::string config_path;
  std::string state_path;   // shear: the consolidated state to start from
  std::string out_path;
  bool resume = false;      // continue from <out>.ckpt.h5 if it exists
  ShearProvenance provenance;
};

std::string checkpoint_path(const std::string& out_path);

// Both throw ConfigError for bad input (nothing written), RunFailure or std::exception
// for a failed run (the last good state is written to <out>.lastgood.h5 when there is one).
void run_prepare(const LoadedShearConfig& cfg, const ShearRunOptions& opt);
void run_shear(const LoadedShearConfig& cfg, const ShearRunOptions& opt);

}  // namespace crushbox::run
