// Hand-written scenes: a YAML file (docs/scene.md lists every key) parsed into a ready
// Simulation plus run settings, and the run itself with its HDF5 output (docs/hdf5.md).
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

struct SceneRunOptions {
  // Adds a /provenance group with the wall-clock time and thread count. Off by default:
  // with it the file is no longer byte-identical between runs.
  bool provenance = false;
  int threads = 0;  // recorded in /provenance only
};

// Root attributes, the static wall table and the frame index.
void write_scene_header(h5::Group& root, const Scene& scene);
// One frame group /frames/<index, 6 digits> holding the current state of `sim`.
void write_frame(h5::Group& frames, std::int64_t index, const Simulation& sim);
// Runs the scene to the end, writing every frame to `out_path` atomically: nothing is
// left at `out_path` (nor a temporary) if this throws.
void run_scene(Scene& scene, const std::string& out_path, const SceneRunOptions& opt = {});

}  // namespace crushbox
