#include "crushbox/run/scene_run.hpp"

#include <cstdint>
#include <vector>

#include "crushbox/io/hdf5.hpp"

namespace crushbox::run {

void run_scene(Scene& scene, const std::string& out_path, const SceneRunOptions& opt) {
  h5::File file = h5::File::create(out_path);
  h5::Group& root = file.root();
  write_scene_header(root, scene);
  if (opt.provenance) write_scene_provenance(root, opt.threads);
  h5::Group frames = root.create_group("frames");
  Simulation& sim = scene.sim;
  sim.params.record_contacts = false;  // contact records are needed on output steps only
  const auto when = output_steps(scene.steps, scene.output_every);
  for (std::size_t k = 0; k < when.size(); ++k) {
    const std::int64_t n = when[k] - sim.step_count();
    if (n > 0) {
      sim.run(n - 1);
      sim.record_next_step();
      sim.step();
    }
    write_frame(frames, static_cast<std::int64_t>(k), sim);
  }
  file.commit();
}

}  // namespace crushbox::run
