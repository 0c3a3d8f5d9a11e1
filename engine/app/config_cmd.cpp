// `crushbox config RUN.yaml [-o FILE.json]`: checks a shear run config and writes it fully
// resolved (every key with the value a run would use), without running anything. The same
// JSON a result file stores as its `config` attribute; docs/parameters.md is generated from
// it (workflow/scripts/docs_parameters.py). Exit 2 with the key named on bad input, 1 if the
// output cannot be written (the path and the cause named).
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "crushbox/io/atomic_file.hpp"
#include "crushbox/io/shear_config.hpp"

namespace crushbox::app {

std::function<int()> add_config_command(CLI::App& app) {
  struct Args {
    std::string config, out;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("config", "check a shear run config and write it fully resolved (JSON)");
  sub->add_option("config", a->config, "run config (YAML)")->required();
  sub->add_option("-o,--output", a->out, "output JSON file (default: standard output)");
  return [sub, a]() {
    if (!sub->parsed()) return -1;
    LoadedShearConfig lc;
    try {
      lc = load_shear_config(a->config);
    } catch (const ConfigError& e) {
      std::fprintf(stderr, "crushbox config: %s\n", e.what());
      return 2;
    }
    const std::string text = lc.resolved.dump(2) + "\n";
    if (a->out.empty()) {
      std::cout << text;
      return 0;
    }
    try {
      write_text_atomic(a->out, text);
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "crushbox config: %s\n", e.what());
      return 1;
    }
    return 0;
  };
}

}  // namespace crushbox::app
