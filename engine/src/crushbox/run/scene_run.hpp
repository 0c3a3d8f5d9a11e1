// Running a hand-written scene (docs/scene.md) to its end, writing its frames to HDF5
// (layout in docs/hdf5.md, written by io/scene). The driver layer: it steps the
// simulation and hands each frame to the scene file format.
#pragma once
#include <string>

#include "crushbox/io/scene.hpp"

namespace crushbox::run {

struct SceneRunOptions {
  // Adds a /provenance group with the wall-clock time and thread count. Off by default:
  // with it the file is no longer byte-identical between runs.
  bool provenance = false;
  int threads = 0;  // recorded in /provenance only
};

// Runs the scene to the end, writing every frame to `out_path` atomically: nothing is
// left at `out_path` (nor a temporary) if this throws.
void run_scene(Scene& scene, const std::string& out_path, const SceneRunOptions& opt = {});

}  // namespace crushbox::run
