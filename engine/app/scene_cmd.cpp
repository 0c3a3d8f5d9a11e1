// placeholder, replaced by the scene runner implementation
#include "commands.hpp"
namespace crushbox::app {
std::function<int()> add_scene_command(CLI::App& app) {
  auto* sub = app.add_subcommand("scene", "run a small hand-written scene");
  return [sub]() { return sub->parsed() ? 1 : -1; };
}
}  // namespace crushbox::app
