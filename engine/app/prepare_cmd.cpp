// `crushbox prepare RUN.yaml -o STATE.h5`: specimen generation, compression and
// consolidation under the servo (docs/shear.md).
#include <memory>

#include "shear_common.hpp"

namespace crushbox::app {

std::function<int()> add_prepare_command(CLI::App& app) {
  auto args = std::make_shared<ShearCmdArgs>();
  auto* sub = app.add_subcommand("prepare", "direct shear: generate and consolidate the specimen, write a state file");
  add_shear_common_options(sub, *args);
  return [sub, args]() {
    if (!sub->parsed()) return -1;
    return run_shear_command("prepare", *args,
                             [](const LoadedShearConfig& c, const run::ShearRunOptions& o) { run::run_prepare(c, o); });
  };
}

}  // namespace crushbox::app
