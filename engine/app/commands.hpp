// Subcommands of the crushbox tool; each lives in its own file and registers itself
// on the CLI11 app. Exit status: 0 ok, 2 bad input (named key/file), 1 runtime failure.
#pragma once
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace crushbox::app {

// Each returns the action to run if its subcommand was chosen.
std::function<int()> add_scene_command(CLI::App& app);
std::function<int()> add_bench_command(CLI::App& app);
std::function<int()> add_prepare_command(CLI::App& app);
std::function<int()> add_shear_command(CLI::App& app);
std::function<int()> add_fragments_command(CLI::App& app);
std::function<int()> add_config_command(CLI::App& app);
std::function<int()> add_keys_command(CLI::App& app);

// The command line as typed (for provenance), set by main().
const std::string& command_line();
void set_command_line(int argc, char** argv);

}  // namespace crushbox::app
