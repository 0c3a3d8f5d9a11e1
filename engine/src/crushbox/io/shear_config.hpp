// Direct shear run configs (docs/shear.md): a strict YAML file with the unit in every key
// name (box_width_mm, axial_stress_kPa), converted once into a plain SI ShearConfig.
// Every error is a ConfigError naming the file, the line and the key path, e.g.
// "run.yaml:7: specimen.porosity: must be in (0, 1)".
#pragma once
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "crushbox/shear/config.hpp"

namespace crushbox {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LoadedShearConfig {
  shear::ShearConfig cfg;
  // Every key with its resolved value, in config units (itself a valid run config).
  nlohmann::ordered_json resolved;
};

LoadedShearConfig load_shear_config(const std::string& path);
LoadedShearConfig parse_shear_config(const std::string& text, const std::string& name = "<config>");
// Every key of the table the parser reads, per section: name, type, unit, default, range,
// source tag and doc (`crushbox keys`; the docs' key tables and engine_keys.json are made
// from it).
nlohmann::ordered_json shear_config_keys();
// The resolved config back to SI (for a config stored in a state file).
LoadedShearConfig shear_config_from_json(const nlohmann::ordered_json& resolved, const std::string& name);

// The first key path (e.g. "shear.velocity_mm_s") at which two resolved configs differ,
// with the value in each (null where the key is absent); an empty key if they are equal.
struct ConfigDifference {
  std::string key;
  nlohmann::ordered_json a, b;
};
ConfigDifference first_difference(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b,
                                  const std::string& prefix = "");
// A value of a ConfigDifference for a message: its JSON text, or "absent".
std::string value_text(const nlohmann::ordered_json& v);

// The sections that decide the consolidated state: a state file made with other values
// cannot be sheared with this config. Returns the first differing key path, or empty.
// contact.stiffness_scale is left out: a shear may soften its state
// (Apparatus::soften_prepared_contacts, which refuses a stiffer run).
std::string prepare_mismatch(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b);

}  // namespace crushbox
