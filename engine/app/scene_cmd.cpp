// `crushbox scene SCENE.yaml -o OUT.h5 [--threads T] [--provenance]`: runs a hand-written
// scene (docs/scene.md) and writes its frames to HDF5 (docs/hdf5.md).
#include <omp.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "crushbox/run/scene_run.hpp"

namespace crushbox::app {

namespace {

struct SceneArgs {
  std::string scene, out;
  int threads = 0;
  bool provenance = false;
};

int run(const SceneArgs& a) {
  // Bad input (exit 2) is found before anything is written.
  Scene scene;
  try {
    scene = load_scene(a.scene);
  } catch (const SceneError& e) {
    std::cerr << "crushbox scene: " << e.what() << "\n";
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path parent = fs::absolute(fs::path(a.out)).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) {
    std::cerr << "crushbox scene: " << a.out << ": output directory " << parent << " does not exist\n";
    return 2;
  }
  if (fs::is_directory(a.out, ec)) {
    std::cerr << "crushbox scene: " << a.out << ": is a directory\n";
    return 2;
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);

  run::SceneRunOptions opt;
  opt.provenance = a.provenance;
  opt.threads = a.threads > 0 ? a.threads : omp_get_max_threads();
  try {
    run::run_scene(scene, a.out, opt);
  } catch (const std::exception& e) {  // run_scene has removed its temporary
    std::cerr << "crushbox scene: " << a.scene << ": run failed: " << e.what() << "\n";
    return 1;
  }
  std::cout << "crushbox scene: wrote " << a.out << " (" << output_steps(scene.steps, scene.output_every).size()
            << " frames, " << scene.sim.particles.size() << " particles, " << scene.steps
            << " steps of dt = " << scene.sim.params.dt << " s)\n";
  return 0;
}

}  // namespace

std::function<int()> add_scene_command(CLI::App& app) {
  auto args = std::make_shared<SceneArgs>();
  auto* sub = app.add_subcommand("scene", "run a small hand-written scene (docs/scene.md), write HDF5 frames");
  sub->add_option("scene", args->scene, "scene file (YAML)")->required();
  sub->add_option("-o,--output", args->out, "output HDF5 file (written atomically)")->required();
  sub->add_option("--threads", args->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--provenance", args->provenance,
                "add a /provenance group (wall-clock time, threads): the file is then no longer byte-identical "
                "between runs");
  return [sub, args]() { return sub->parsed() ? run(*args) : -1; };
}

}  // namespace crushbox::app
