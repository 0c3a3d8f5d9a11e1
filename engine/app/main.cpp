#include <exception>
#include <iostream>
#include <vector>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"crushbox: discrete element engine for particle crushing in direct shear"};
  app.require_subcommand(1);
  std::vector<std::function<int()>> actions = {
      crushbox::app::add_scene_command(app),
      crushbox::app::add_bench_command(app),
  };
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
