// `crushbox shear RUN.yaml --state STATE.h5 -o RESULT.h5`: shears a consolidated specimen
// (docs/shear.md).
#include <memory>

#include "shear_common.hpp"

namespace crushbox::app {

std::function<int()> add_shear_command(CLI::App& app) {
  auto args = std::make_shared<ShearCmdArgs>();
  auto* sub = app.add_subcommand("shear", "direct shear: shear a consolidated state, write the result file");
  add_shear_common_options(sub, *args);
  sub->add_option("--state", args->state, "consolidated state from `crushbox prepare`")->required();
  return [sub, args]() {
    if (!sub->parsed()) return -1;
    return run_shear_command("shear", *args,
                             [](const LoadedShearConfig& c, const run::ShearRunOptions& o) { run::run_shear(c, o); });
  };
}

}  // namespace crushbox::app
