// Subcommands of the crushbox tool; each lives in its own file and registers itself
// on the CLI11 app. Exit status: 0 ok, 2 bad input (named key/file), 1 runtime failure.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace crushbox::app {

// Each returns the action to run if its subcommand was chosen.
std::function<int()> add_scene_command(CLI::App& app);
std::function<int()> add_bench_command(CLI::App& app);

}  // namespace crushbox::app
