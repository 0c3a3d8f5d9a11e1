// `crushbox fragments --diameter-mm D --seed S --parent-id ID -o FILE.json`: the fragment
// pattern of docs/spec.md §2.3 from the engine's own code (physics/fragment_geometry.hpp),
// for Fig. 6: the parent and its four children at birth and grown, in metres. Written
// atomically.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "crushbox/io/atomic_file.hpp"
#include "crushbox/physics/fragment_geometry.hpp"

namespace crushbox::app {

std::function<int()> add_fragments_command(CLI::App& app) {
  struct Args {
    double diameter_mm = 5.0;
    std::uint64_t seed = 1;
    std::int64_t parent_id = 0;
    std::string out;
  };
  auto a = std::make_shared<Args>();
  auto* sub = app.add_subcommand("fragments", "write the Apollonian fragment pattern of one parent (JSON, metres)");
  sub->add_option("--diameter-mm", a->diameter_mm, "parent diameter [mm]")->check(CLI::PositiveNumber);
  sub->add_option("--seed", a->seed, "crushing seed (orientation stream of the parent id)");
  sub->add_option("--parent-id", a->parent_id, "parent particle id")->check(CLI::NonNegativeNumber);
  sub->add_option("-o,--output", a->out, "output JSON file")->required();
  return [sub, a]() {
    if (!sub->parsed()) return -1;
    SphereState parent;
    parent.r = 0.5e-3 * a->diameter_mm;
    parent.m = 1.0;
    const Mat3 rot = fragment_rotation(a->seed, a->parent_id);
    const auto kids = apollonian_children(parent, rot);
    nlohmann::ordered_json j;
    j["units"] = "m";
    j["seed"] = a->seed;
    j["parent_id"] = a->parent_id;
    j["parent"] = {{"x", {parent.x.x(), parent.x.y(), parent.x.z()}}, {"r", parent.r}};
    j["children"] = nlohmann::ordered_json::array();
    for (const SphereState& c : kids)
      j["children"].push_back({{"x", {c.x.x(), c.x.y(), c.x.z()}}, {"r_birth", c.r}, {"r_final", fragment_final_radius(parent.r)}});
    try {
      write_text_atomic(a->out, j.dump(2) + "\n");
    } catch (const std::runtime_error& e) {
      std::fprintf(stderr, "crushbox fragments: %s\n", e.what());
      return 1;
    }
    return 0;
  };
}

}  // namespace crushbox::app
