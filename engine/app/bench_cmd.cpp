// placeholder, replaced by the benchmark implementation
#include "commands.hpp"
namespace crushbox::app {
std::function<int()> add_bench_command(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "throughput benchmark");
  return [sub]() { return sub->parsed() ? 1 : -1; };
}
}  // namespace crushbox::app
