// Hand-written scenes: a YAML file (docs/scene.md lists every key) parsed into a ready
// Simulation plus run settings, and the scene's HDF5 output file (docs/hdf5.md). The run
// itself, which steps the scene and writes its frames, is run/scene_run.
//
// Every scene error is a SceneError whose message names the file, the line and the key
// path, e.g. "scene.yaml:12: particles[3].radius: must be > 0".
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "crushbox/core/simulation.hpp"

namespace crushbox {

namespace h5 {
class Group;
}

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Scene {
  Simulation sim;                 // init() already called: ready to step
  std::int64_t steps = 0;         // steps to run
  std::int64_t output_every = 1;  // steps between output frames
  std::string description;
  // The scene with every default filled in and derived values resolved (dt, skin, wall
  // axes); itself a valid scene (JSON is YAML).
  nlohmann::ordered_json resolved;
};

// Parses a scene file. Throws SceneError (missing file, YAML syntax, bad key or value).
Scene load_scene(const std::string& path);
// Parses scene text; `name` stands for the file in messages.
Scene parse_scene(const std::string& text, const std::string& name = "<scene>");

// Steps at which frames are written: 0, output_every, 2·output_every, ..., and `steps`
// itself if it is not a multiple.
std::vector<std::int64_t> output_steps(std::int64_t steps, std::int64_t output_every);

// ---- output (layout in docs/hdf5.md)

// Root attributes, the static wall table and the frame index.
void write_scene_header(h5::Group& root, const Scene& scene);
// The /provenance group: the wall-clock time now (UTC) and the thread count. With it the
// file is no longer byte-identical between runs.
void write_scene_provenance(h5::Group& root, int threads);
// One frame group /frames/<index, 6 digits> holding the current state of `sim`.
void write_frame(h5::Group& frames, std::int64_t index, const Simulation& sim);

}  // namespace crushbox
