#include <exception>
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"

namespace crushbox::app {
namespace {
std::string g_command_line;
}
const std::string& command_line() { return g_command_line; }
void set_command_line(int argc, char** argv) {
  g_command_line.clear();
  for (int k = 0; k < argc; ++k) g_command_line += (k ? " " : "") + std::string(argv[k]);
}
}  // namespace crushbox::app

int main(int argc, char** argv) {
  CLI::App app{"crushbox: discrete element engine for particle crushing in direct shear"};
  app.require_subcommand(1);
  std::vector<std::function<int()>> actions = {
      crushbox::app::add_scene_command(app),
      crushbox::app::add_bench_command(app),
      crushbox::app::add_prepare_command(app),
      crushbox::app::add_shear_command(app),
      crushbox::app::add_fragments_command(app),
      crushbox::app::add_config_command(app),
      crushbox::app::add_keys_command(app),
  };
  crushbox::app::set_command_line(argc, argv);
  // Past a file-size limit (ulimit -f) a write then fails with EFBIG, reported with the
  // path like any other write error, instead of the process dying of SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    for (auto& a : actions)
      if (a) {
        const int rc = a();
        if (rc >= 0) return rc;
      }
  } catch (const std::exception& e) {
    std::cerr << "crushbox: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
