// State, checkpoint and result files of the direct shear apparatus (layout in
// docs/shear.md). A state file (the end of `crushbox prepare`, or a checkpoint of either
// stage) holds everything needed to continue bit for bit: particles in their storage
// order with every field, contact history by id, walls with their last loads, servo and
// stage, the generator state, and the series and snapshots so far.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "crushbox/io/shear_config.hpp"
#include "crushbox/shear/apparatus.hpp"

namespace crushbox {

namespace h5 {
class Group;
}

// The layout version of state and result files, their root attribute format_version (the
// versions and what each holds: docs/shear.md, "Format versions"). Version 1 is every file
// written before the version was kept: items were added to that layout one at a time without
// a bump, so a version-1 file may lack any of them and is read with what the engine of before
// assumed in their place. Version 2 has the same layout with every item written, and a
// reader requires them all. A file of a version above kShearFormatVersion is refused.
inline constexpr std::int64_t kShearFormatVersion = 2;
// The first version that holds every item version 1 added along the way.
inline constexpr std::int64_t kVersionCompleteLayout = 2;

struct ShearProvenance {
  bool enabled = true;
  std::string command_line, start_utc;
  int threads = 0;
};

// Full state into `root` (root attributes, /state, /consolidation, /gradation, series,
// snapshots). `history` must be the contact history of the current state (taken right
// after a forced rebuild request, see docs/shear.md).
void write_shear_state(h5::Group& root, const shear::Apparatus& a, const nlohmann::ordered_json& config,
                       const std::vector<Simulation::HistoryEntry>& history);
// A state file that cannot be used: not a state, a dataset of the wrong shape or type, a
// config attribute that is not JSON. Bad input (exit status 2, like a ConfigError); the
// message names the file and the dataset or attribute.
class StateError : public ConfigError {
 public:
  using ConfigError::ConfigError;
};

// The resolved config stored in a state file.
nlohmann::ordered_json read_state_config(const std::string& path);
// The stage a state file was saved in (a prepare checkpoint: compress or consolidate; the
// end of prepare: consolidated; a shear checkpoint: shear).
shear::Stage read_state_stage(const std::string& path);
// Restores a state file into `a` (constructed from the file's config): after this the
// next step is the one the saved run would have taken. Every dataset's type and shape is
// checked against the particle, wall, contact and row counts; throws StateError. All three
// readers check format_version first (1 to kShearFormatVersion, else StateError).
void read_shear_state(const std::string& path, shear::Apparatus& a);

// The result of `crushbox shear`.
void write_shear_result(h5::Group& root, const shear::Apparatus& a, const nlohmann::ordered_json& config);
void write_provenance(h5::Group& root, const ShearProvenance& p, const std::string& end_utc);

}  // namespace crushbox
