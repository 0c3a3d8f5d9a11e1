// Reader for the LAMMPS data files written by ../shared/bench/peers (atom_style sphere:
// "id type diameter density x y z [ix iy iz]", SI units), so the benchmark can run on
// the very packing the peers use.
#pragma once
#include <string>
#include <vector>

#include "crushbox/types.hpp"

namespace crushbox {

struct LammpsSphere {
  long id;
  double diameter;  // [m]
  double density;   // [kg/m³]
  Vec3 x;           // [m], unwrapped into the box
};

struct LammpsData {
  Vec3 lo, hi;  // box bounds [m]
  std::vector<LammpsSphere> atoms;
};

// Throws std::runtime_error naming the file and line on malformed input.
LammpsData read_lammps_data(const std::string& path);

}  // namespace crushbox
