// `crushbox keys`: every shear run-config key of the engine's key table (section, name, type,
// unit, default, range, source tag, doc) as JSON on standard output. docs/shear.md's key
// tables (workflow/scripts/docs_keys.py), docs/parameters.md and
// workflow/schemas/engine_keys.json are generated from it.
#include <iostream>

#include "commands.hpp"
#include "crushbox/io/shear_config.hpp"

namespace crushbox::app {

std::function<int()> add_keys_command(CLI::App& app) {
  auto* sub = app.add_subcommand("keys", "list every shear run-config key with unit, default, range and doc (JSON)");
  return [sub]() {
    if (!sub->parsed()) return -1;
    std::cout << shear_config_keys().dump(1) << "\n";
    return 0;
  };
}

}  // namespace crushbox::app
