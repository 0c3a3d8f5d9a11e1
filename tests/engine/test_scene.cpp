// Scene files (docs/scene.md), the HDF5 layer and the `crushbox scene` command
// (docs/hdf5.md): defaults, one test per class of input error (the message must name
// the file, the line and the key path), atomic and byte-deterministic output.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>

#include "crushbox/io/hdf5.hpp"
#include "crushbox/io/scene.hpp"
#include "crushbox/run/scene_run.hpp"

using namespace crushbox;
namespace fs = std::filesystem;

namespace {

const std::string kMinimal =
    "steps: 10\n"
    "output_every: 5\n"
    "particles:\n"
    "  - position: [0, 0, 0]\n"
    "    radius: 0.0025\n";

// The message of the SceneError that parsing `text` (named t.yaml) throws.
std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "t.yaml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(no error)";
}

// A scratch directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("crushbox_test_scene_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), fs::directory_iterator()));
  }
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Runs the built `crushbox` with arguments; returns its exit status.
int run_crushbox(const std::string& args, const std::string& log) {
  const std::string cmd = std::string("'") + CRUSHBOX_EXE + "' " + args + " >'" + log + "' 2>&1";
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string example(const std::string& name) {
  return std::string(CRUSHBOX_SOURCE_DIR) + "/examples/scenes/" + name;
}

}  // namespace

// ------------------------------------------------------------------ parsing: defaults

TEST(SceneParse, DefaultsFilledIn) {
  Scene s = parse_scene(kMinimal, "t.yaml");
  const Simulation& sim = s.sim;
  EXPECT_EQ(s.steps, 10);
  EXPECT_EQ(s.output_every, 5);
  ASSERT_EQ(sim.particles.size(), 1u);
  EXPECT_EQ(sim.particles.id[0], 0);
  EXPECT_DOUBLE_EQ(sim.particles.r[0], 0.0025);
  EXPECT_DOUBLE_EQ(sim.particles.m[0], 2650.0 * sphere_volume(0.0025));  // default density
  EXPECT_EQ(sim.particles.fixed[0], 0);
  EXPECT_EQ(sim.particles.v[0], Vec3::Zero());
  EXPECT_EQ(sim.particles.w[0], Vec3::Zero());
  const ContactParams d;
  EXPECT_EQ(sim.params.contact.kn, d.kn);
  EXPECT_EQ(sim.params.contact.ks, d.ks);
  EXPECT_EQ(sim.params.contact.mu, d.mu);
  EXPECT_EQ(sim.params.contact.mu_roll, d.mu_roll);
  EXPECT_EQ(sim.params.contact.beta_n, d.beta_n);
  EXPECT_EQ(sim.params.contact.beta_s, d.beta_s);
  EXPECT_EQ(sim.params.contact.rolling, d.rolling);
  EXPECT_EQ(sim.params.local_damping, 0.0);
  EXPECT_EQ(sim.params.gravity, Vec3::Zero());
  EXPECT_FALSE(sim.domain.any_periodic());
  EXPECT_TRUE(sim.walls.empty());
  EXPECT_DOUBLE_EQ(sim.params.dt, sim.stable_time_step(0.2));  // dt_safety default 0.2
  EXPECT_GT(sim.params.skin, 0.0);                             // resolved by init()
  EXPECT_EQ(s.resolved["dt"].get<double>(), sim.params.dt);
  EXPECT_EQ(s.resolved["particles"][0]["density"].get<double>(), 2650.0);
}

TEST(SceneParse, EveryKey) {
  const std::string text =
      "description: all keys\n"
      "steps: 2e3\n"  // integral floats are accepted for counts
      "output_every: 100\n"
      "dt: 1.0e-8\n"
      "skin: 0.0004\n"
      "gravity: [0, 0, -9.81]\n"
      "local_damping: 0.7\n"
      "contact: {kn: 1.0e8, ks: 2.0e7, mu: 0.3, mu_roll: 0.05, beta_n: 0.1, beta_s: 0.2, rolling: false}\n"
      "periodic:\n"
      "  axes: [true, true, false]\n"
      "  lo: [0, 0, 0]\n"
      "  hi: [0.02, 0.03, 0]\n"
      "  pure_shear: {rate: 1.0, compress_axis: x, extend_axis: y}\n"
      "walls:\n"
      "  - name: floor\n"
      "    centre: [0, 0, -0.003]\n"
      "    normal: [0, 0, 2]\n"
      "    u: [1, 1, 0]\n"
      "    half_u: 0.05\n"
      "    velocity: [0.01, 0, 0]\n"
      "    friction: 0.2\n"
      "    rolling_friction: 0.1\n"
      "particles:\n"
      "  - {position: [0.005, 0.005, 0], velocity: [1, 2, 3], spin: [4, 5, 6], radius: 0.002,\n"
      "     density: 1000, fixed: false}\n"
      "  - {position: [0.012, 0.005, 0], radius: 0.002, fixed: true, velocity: [1, 0, 0]}\n";
  Scene s = parse_scene(text, "t.yaml");
  const Simulation& sim = s.sim;
  EXPECT_EQ(s.description, "all keys");
  EXPECT_EQ(s.steps, 2000);
  EXPECT_EQ(sim.params.dt, 1.0e-8);
  EXPECT_EQ(sim.params.skin, 0.0004);
  EXPECT_EQ(sim.params.gravity, Vec3(0, 0, -9.81));
  EXPECT_EQ(sim.params.local_damping, 0.7);
  EXPECT_EQ(sim.params.contact.kn, 1.0e8);
  EXPECT_EQ(sim.params.contact.ks, 2.0e7);
  EXPECT_EQ(sim.params.contact.mu, 0.3);
  EXPECT_EQ(sim.params.contact.mu_roll, 0.05);
  EXPECT_EQ(sim.params.contact.beta_n, 0.1);
  EXPECT_EQ(sim.params.contact.beta_s, 0.2);
  EXPECT_FALSE(sim.params.contact.rolling);
  EXPECT_TRUE(sim.domain.periodic[0] && sim.domain.periodic[1] && !sim.domain.periodic[2]);
  EXPECT_EQ(sim.domain.hi0, Vec3(0.02, 0.03, 0));
  EXPECT_TRUE(sim.domain.shear.on);
  EXPECT_EQ(sim.domain.shear.compress_axis, 0);
  EXPECT_EQ(sim.domain.shear.extend_axis, 1);
  ASSERT_EQ(sim.walls.size(), 1u);
  const Wall& w = sim.walls[0];
  EXPECT_EQ(w.name, "floor");
  EXPECT_EQ(w.normal, Vec3(0, 0, 1));  // normalised
  EXPECT_NEAR(w.u.x(), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(w.u.y(), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(w.half_u, 0.05);
  EXPECT_TRUE(std::isinf(w.half_v));  // default: unbounded
  EXPECT_EQ(w.velocity, Vec3(0.01, 0, 0));
  EXPECT_EQ(w.friction, 0.2);
  EXPECT_EQ(w.rolling_friction, 0.1);
  ASSERT_EQ(sim.particles.size(), 2u);
  const auto i0 = sim.particles.index_of(0), i1 = sim.particles.index_of(1);
  EXPECT_EQ(sim.particles.v[i0], Vec3(1, 2, 3));
  EXPECT_EQ(sim.particles.w[i0], Vec3(4, 5, 6));
  EXPECT_DOUBLE_EQ(sim.particles.m[i0], 1000.0 * sphere_volume(0.002));
  EXPECT_EQ(sim.particles.fixed[i1], 1);
  EXPECT_EQ(sim.particles.v[i1], Vec3::Zero());  // fixed particles do not move
  EXPECT_TRUE(s.resolved["walls"][0]["half_v"].is_null());
}

TEST(SceneParse, PeriodicAxesAsNames) {
  Scene s = parse_scene(kMinimal + "periodic: {axes: [x, z], lo: [0, 0, 0], hi: [0.02, 0, 0.02]}\n", "t.yaml");
  EXPECT_TRUE(s.sim.domain.periodic[0]);
  EXPECT_FALSE(s.sim.domain.periodic[1]);
  EXPECT_TRUE(s.sim.domain.periodic[2]);
}

TEST(SceneParse, ResolvedSceneParsesBackToItself) {
  const std::string text = kMinimal +
                           "walls:\n"
                           "  - {name: floor, centre: [0, 0, -0.0025], normal: [0, 0, 1]}\n"
                           "periodic: {axes: [x, y], lo: [-0.01, -0.01, 0], hi: [0.01, 0.01, 0]}\n";
  Scene a = parse_scene(text, "t.yaml");
  Scene b = parse_scene(a.resolved.dump(2), "resolved");
  EXPECT_EQ(a.resolved.dump(), b.resolved.dump());
}

TEST(SceneParse, OutputSteps) {
  EXPECT_EQ(output_steps(10, 5), (std::vector<std::int64_t>{0, 5, 10}));
  EXPECT_EQ(output_steps(11, 5), (std::vector<std::int64_t>{0, 5, 10, 11}));
  EXPECT_EQ(output_steps(0, 5), (std::vector<std::int64_t>{0}));
  EXPECT_EQ(output_steps(3, 5), (std::vector<std::int64_t>{0, 3}));
}

// ------------------------------------------------------------------ parsing: errors

TEST(SceneErrors, UnknownKey) {
  EXPECT_EQ(error_of(kMinimal + "stepz: 3\n"),
            "t.yaml:6: stepz: unknown key (allowed here: description, particles, walls, contact, local_damping, "
            "gravity, periodic, dt, dt_safety, skin, steps, output_every)");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\nparticles:\n  - position: [0, 0, 0]\n    radius: 0.001\n"
                     "  - position: [0, 0, 1]\n    raduis: 0.001\n"),
            "t.yaml:7: particles[1].raduis: unknown key (allowed here: position, velocity, spin, radius, density, "
            "fixed)");
  EXPECT_EQ(error_of(kMinimal + "contact:\n  kn: 1\n  k_n: 2\n").substr(0, 28), "t.yaml:8: contact.k_n: unkno");
  EXPECT_EQ(error_of(kMinimal + "steps: 3\n"), "t.yaml:6: steps: duplicate key");
}

TEST(SceneErrors, WrongType) {
  EXPECT_EQ(error_of("steps: ten\noutput_every: 1\nparticles: [{position: [0, 0, 0], radius: 1}]\n"),
            "t.yaml:1: steps: expected an integer, got 'ten'");
  EXPECT_EQ(error_of("steps: 1.5\noutput_every: 1\nparticles: [{position: [0, 0, 0], radius: 1}]\n"),
            "t.yaml:1: steps: expected an integer, got '1.5'");
  EXPECT_EQ(error_of(kMinimal + "gravity: [0, 0]\n"),
            "t.yaml:6: gravity: expected a list of 3 numbers [x, y, z], got a list of 2");
  EXPECT_EQ(error_of(kMinimal + "gravity: [0, 0, down]\n"), "t.yaml:6: gravity[2]: expected a number, got 'down'");
  EXPECT_EQ(error_of(kMinimal + "gravity: -9.81\n"),
            "t.yaml:6: gravity: expected a list of 3 numbers [x, y, z], got '-9.81'");
  EXPECT_EQ(error_of(kMinimal + "contact: {rolling: yes}\n"),
            "t.yaml:6: contact.rolling: expected true or false, got 'yes'");
  EXPECT_EQ(error_of(kMinimal + "contact: [1, 2]\n"),
            "t.yaml:6: contact: expected a mapping (key: value lines), got a list");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\nparticles:\n  - position: [0, 0, 0]\n    radius:\n"),
            "t.yaml:5: particles[0].radius: expected a number, got nothing");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\nparticles: {position: [0, 0, 0]}\n"),
            "t.yaml:3: particles: expected a list of particles, got a mapping");
  EXPECT_EQ(error_of(kMinimal + "dt: .inf\n"), "t.yaml:6: dt: must be a finite number");
  EXPECT_EQ(error_of(kMinimal + "periodic: {axes: [x, w], lo: [0, 0, 0], hi: [1, 1, 1]}\n"),
            "t.yaml:6: periodic.axes: expected axis names like [x, y] or three flags like [true, true, false]");
}

TEST(SceneErrors, OutOfRange) {
  const std::string two = "steps: 1\noutput_every: 1\nparticles:\n  - {position: [0, 0, 0], radius: 0.001}\n";
  EXPECT_EQ(error_of(two + "  - {position: [0, 0, 1], radius: 0}\n"), "t.yaml:5: particles[1].radius: must be > 0 [m]");
  EXPECT_EQ(error_of(two + "  - {position: [0, 0, 1], radius: 0.001, density: -3}\n"),
            "t.yaml:5: particles[1].density: must be > 0 [kg/m^3]");
  EXPECT_EQ(error_of(kMinimal + "dt: 0\n"), "t.yaml:6: dt: must be > 0 [s]");
  EXPECT_EQ(error_of(kMinimal + "dt_safety: 1.5\n"), "t.yaml:6: dt_safety: must be in (0, 1]");
  EXPECT_EQ(error_of(kMinimal + "dt: 1e-8\ndt_safety: 0.1\n"), "t.yaml:7: dt_safety: give either dt or dt_safety, not both");
  EXPECT_EQ(error_of(kMinimal + "contact:\n  ks: -1\n"), "t.yaml:7: contact.ks: must be >= 0 [N/m]");
  EXPECT_EQ(error_of(kMinimal + "contact:\n  kn: 0\n"), "t.yaml:7: contact.kn: must be > 0 [N/m]");
  EXPECT_EQ(error_of(kMinimal + "contact:\n  mu: -0.1\n"), "t.yaml:7: contact.mu: must be >= 0");
  EXPECT_EQ(error_of(kMinimal + "contact:\n  beta_n: 1\n"), "t.yaml:7: contact.beta_n: must be in [0, 1)");
  EXPECT_EQ(error_of(kMinimal + "contact:\n  beta_s: -0.5\n"), "t.yaml:7: contact.beta_s: must be in [0, 1)");
  EXPECT_EQ(error_of(kMinimal + "local_damping: 1.0\n"), "t.yaml:6: local_damping: must be in [0, 1)");
  EXPECT_EQ(error_of(kMinimal + "skin: -1\n"), "t.yaml:6: skin: must be >= 0 [m] (0 = automatic)");
  EXPECT_EQ(error_of("steps: -1\noutput_every: 1\nparticles: [{position: [0, 0, 0], radius: 1}]\n"),
            "t.yaml:1: steps: must be >= 0");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 0\nparticles: [{position: [0, 0, 0], radius: 1}]\n"),
            "t.yaml:2: output_every: must be >= 1");
  const std::string walls = kMinimal + "walls:\n";
  EXPECT_EQ(error_of(walls + "  - {centre: [0, 0, 0], normal: [0, 0, 0]}\n"),
            "t.yaml:7: walls[0].normal: must be a non-zero vector");
  EXPECT_EQ(error_of(walls + "  - {centre: [0, 0, 0], normal: [0, 0, 1], friction: -1}\n"),
            "t.yaml:7: walls[0].friction: must be >= 0");
  EXPECT_EQ(error_of(walls + "  - {centre: [0, 0, 0], normal: [0, 0, 1], rolling_friction: -1}\n"),
            "t.yaml:7: walls[0].rolling_friction: must be >= 0");
  EXPECT_EQ(error_of(walls + "  - {centre: [0, 0, 0], normal: [0, 0, 1], half_u: 0}\n"),
            "t.yaml:7: walls[0].half_u: must be > 0 [m] (or .inf)");
  EXPECT_EQ(error_of(walls + "  - {centre: [0, 0, 0], normal: [0, 0, 1], u: [0, 0, 3]}\n"),
            "t.yaml:7: walls[0].u: must be a non-zero vector not parallel to the normal");
  EXPECT_EQ(error_of(walls + "  - {name: a, centre: [0, 0, 0], normal: [0, 0, 1]}\n"
                             "  - {name: a, centre: [0, 0, 1], normal: [0, 0, -1]}\n"),
            "t.yaml:8: walls[1].name: duplicate wall name 'a'");
  EXPECT_EQ(error_of(kMinimal + "periodic: {axes: [x], lo: [0, 0, 0], hi: [0, 1, 1]}\n"),
            "t.yaml:6: periodic.hi: must exceed lo on the periodic axis x");
  EXPECT_EQ(error_of(kMinimal + "periodic: {axes: [x], lo: [0, 0, 0], hi: [0.003, 1, 1]}\n").substr(0, 55),
            "t.yaml:6: periodic: periodic length along x is 0.003 m,");
  EXPECT_EQ(error_of(kMinimal + "dt: 0.1\nperiodic: {axes: [x, y], lo: [0, 0, 0], hi: [1, 1, 1],\n"
                                "  pure_shear: {rate: 1, compress_axis: x, extend_axis: y}}\n")
                .substr(0, 42),
            "t.yaml:7: periodic.pure_shear.rate: the co");
  EXPECT_EQ(error_of(kMinimal + "periodic: {axes: [x, y], lo: [0, 0, 0], hi: [1, 1, 1],\n"
                                "  pure_shear: {rate: 1, compress_axis: x, extend_axis: z}}\n"),
            "t.yaml:7: periodic.pure_shear.extend_axis: must be a periodic axis");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\nparticles: []\n"),
            "t.yaml:3: particles: must hold at least one particle");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\nparticles: [{position: [0, 0, 0], radius: 1, fixed: true}]\n"),
            "t.yaml:3: particles: every particle is fixed, so dt_safety cannot set the time step: give dt");
}

TEST(SceneErrors, MissingRequiredKey) {
  EXPECT_EQ(error_of("output_every: 1\nparticles: [{position: [0, 0, 0], radius: 1}]\n"),
            "t.yaml:1: steps: required key is missing");
  EXPECT_EQ(error_of("steps: 1\nparticles: [{position: [0, 0, 0], radius: 1}]\n"),
            "t.yaml:1: output_every: required key is missing");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\n"), "t.yaml:1: particles: required key is missing");
  EXPECT_EQ(error_of("steps: 1\noutput_every: 1\nparticles:\n  - {position: [0, 0, 0], radius: 1}\n"
                     "  - position: [0, 0, 3]\n    velocity: [0, 0, 1]\n"),
            "t.yaml:5: particles[1].radius: required key is missing");
  EXPECT_EQ(error_of(kMinimal + "walls:\n  - name: floor\n    centre: [0, 0, 0]\n"),
            "t.yaml:7: walls[0].normal: required key is missing");
  EXPECT_EQ(error_of(kMinimal + "periodic:\n  axes: [x]\n  hi: [1, 1, 1]\n"),
            "t.yaml:7: periodic.lo: required key is missing");
}

TEST(SceneErrors, SyntaxAndFile) {
  EXPECT_EQ(error_of("steps: 1\nparticles: [{position: [0, 0, 0}\n").substr(0, 28), "t.yaml:2: YAML syntax error:");
  EXPECT_EQ(error_of(""), "t.yaml: the scene is empty (needs at least particles, steps, output_every)");
  EXPECT_EQ(error_of("- 1\n- 2\n"), "t.yaml:1: expected a mapping (key: value lines), got a list");
  try {
    load_scene("/nonexistent/scene.yaml");
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scene.yaml: cannot open the scene file");
  }
}

// A second document would be ignored without a word; a directory is not an empty scene.
TEST(SceneErrors, SecondDocumentAndDirectory) {
  EXPECT_EQ(error_of(kMinimal + "---\nsteps: 20\n"),
            "t.yaml:7: a second YAML document starts here (after ---): the file must hold exactly one");
  TempDir dir;
  try {
    load_scene(dir.path.string());
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), dir.path.string() + ": is a directory, not a scene file");
  }
}

// ------------------------------------------------------------------ HDF5 layer

TEST(Hdf5, WriteReadRoundTrip) {
  TempDir dir;
  const std::string path = dir / "a.h5";
  {
    h5::File f = h5::File::create(path);
    h5::Group& root = f.root();
    root.set_attr("name", "crushbox");
    root.set_attr("empty", "");
    root.set_attr("pi", 3.25);
    root.set_attr("n", std::int64_t{-7});
    h5::Group g = root.create_group("data");
    g.write_rows("x", std::vector<double>{1, 2, 3, 4, 5, 6}, 3);
    g.write("id", std::vector<std::int64_t>{5, -1});
    g.write("flag", std::vector<std::uint8_t>{0, 1, 255});
    g.write("none", std::vector<double>{});
    g.write_strings("names", {"floor", "", "top platen"});
    h5::Dataset e = g.create_extensible<double>("series", {2}, 4);
    e.append(std::vector<double>{1, 2});
    e.append(std::vector<double>{3, 4, 5, 6});
    // Not committed yet: only the temporary exists.
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::exists(f.temp_path()));
    f.commit();
  }
  EXPECT_EQ(dir.entries(), 1u);  // the temporary is gone
  h5::File f = h5::File::open(path);
  const h5::Group& root = f.root();
  EXPECT_EQ(root.attr_string("name"), "crushbox");
  EXPECT_EQ(root.attr_string("empty"), "");
  EXPECT_EQ(root.attr_double("pi"), 3.25);
  EXPECT_EQ(root.attr_int64("n"), -7);
  EXPECT_EQ(root.children(), (std::vector<std::string>{"data"}));
  h5::Group g = root.group("data");
  auto x = g.read<double>("x");
  EXPECT_EQ(x.shape, (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(x(1, 2), 6.0);
  EXPECT_EQ(g.read<std::int64_t>("id").data, (std::vector<std::int64_t>{5, -1}));
  EXPECT_EQ(g.read<std::uint8_t>("flag").data, (std::vector<std::uint8_t>{0, 1, 255}));
  EXPECT_EQ(g.read<double>("none").data.size(), 0u);
  EXPECT_EQ(g.read_strings("names"), (std::vector<std::string>{"floor", "", "top platen"}));
  auto s = g.read<double>("series");
  EXPECT_EQ(s.shape, (std::vector<hsize_t>{3, 2}));
  EXPECT_EQ(s.data, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_TRUE(g.has("x"));
  EXPECT_FALSE(g.has("y"));
  EXPECT_TRUE(root.has("data/x"));
  EXPECT_FALSE(root.has("nope/x"));
}

TEST(Hdf5, UncommittedFileLeavesNothing) {
  TempDir dir;
  {
    h5::File f = h5::File::create(dir / "b.h5");
    f.root().write("x", std::vector<double>{1});
  }
  EXPECT_EQ(dir.entries(), 0u);
  try {
    h5::File f = h5::File::create(dir / "c.h5");
    f.root().create_group("g");
    f.root().create_group("g");  // fails: exists
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("c.h5: /g: cannot create group"), std::string::npos) << e.what();
  }
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(Hdf5, ErrorsNameFileAndObject) {
  TempDir dir;
  {
    h5::File f = h5::File::create(dir / "d.h5");
    f.root().create_group("frames").write("x", std::vector<double>{1});
    f.commit();
  }
  h5::File f = h5::File::open(dir / "d.h5");
  try {
    f.root().group("frames").read<double>("nope");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), dir / "d.h5" + ": /frames/nope: no such dataset");
  }
  try {
    h5::File::open(dir / "missing.h5");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(dir / "missing.h5" + ": cannot open HDF5 file", 0), 0u) << e.what();
  }
}

TEST(Hdf5, SameContentSameBytes) {
  TempDir dir;
  for (const char* name : {"e1.h5", "e2.h5"}) {
    h5::File f = h5::File::create(dir / name);
    h5::Group g = f.root().create_group("g");
    g.set_attr("a", 1.5);
    g.write("x", std::vector<double>{1, 2, 3});
    g.create_extensible<std::int64_t>("y", {}, 8).append(std::vector<std::int64_t>{1, 2});
    f.commit();
    sleep(1);  // a time stamp, if any, would differ
  }
  EXPECT_EQ(read_bytes(dir / "e1.h5"), read_bytes(dir / "e2.h5"));
}

// ------------------------------------------------------------------ run and output

TEST(SceneRun, FramesContactsWalls) {
  // A sphere resting on a floor and touching a second, fixed sphere.
  const std::string text =
      "steps: 7\n"
      "output_every: 3\n"
      "dt: 1.0e-8\n"
      "walls: [{name: floor, centre: [0, 0, 0], normal: [0, 0, 1]}]\n"
      "particles:\n"
      "  - {position: [0.00499, 0, 0.00249], radius: 0.0025, fixed: true}\n"
      "  - {position: [0, 0, 0.00249], radius: 0.0025}\n";
  Scene s = parse_scene(text, "t.yaml");
  TempDir dir;
  run::run_scene(s, dir / "out.h5");
  EXPECT_EQ(dir.entries(), 1u);
  h5::File f = h5::File::open(dir / "out.h5");
  const h5::Group& root = f.root();
  EXPECT_EQ(root.attr_string("format"), "crushbox.scene");
  EXPECT_EQ(root.attr_string("crushbox_version"), CRUSHBOX_VERSION);
  EXPECT_EQ(root.attr_string("scene"), s.resolved.dump());
  EXPECT_EQ(root.read<std::int64_t>("frame_step").data, (std::vector<std::int64_t>{0, 3, 6, 7}));
  h5::Group frames = root.group("frames");
  EXPECT_EQ(frames.children(), (std::vector<std::string>{"000000", "000001", "000002", "000003"}));
  EXPECT_EQ(root.read_strings("walls/name"), (std::vector<std::string>{"floor"}));

  // Frame 0: the initial state, no forces, no contacts.
  h5::Group f0 = frames.group("000000");
  EXPECT_EQ(f0.attr_int64("step"), 0);
  EXPECT_EQ(f0.read<double>("particles/f").data, std::vector<double>(6, 0.0));
  EXPECT_EQ(f0.read<double>("contacts/fn").data.size(), 0u);

  h5::Group last = frames.group("000003");
  EXPECT_EQ(last.attr_int64("step"), 7);
  EXPECT_DOUBLE_EQ(last.attr_double("time"), 7e-8);
  EXPECT_EQ(last.read<std::int64_t>("particles/id").data, (std::vector<std::int64_t>{0, 1}));
  EXPECT_EQ(last.read<double>("particles/stress").shape, (std::vector<hsize_t>{2, 6}));
  EXPECT_EQ(last.read<std::int32_t>("particles/coordination").data, (std::vector<std::int32_t>{2, 2}));
  // Contacts: the pair (ids 0, 1), then one wall contact for each sphere.
  EXPECT_EQ(last.read<std::int64_t>("contacts/id_i").data, (std::vector<std::int64_t>{0, 0, 1}));
  EXPECT_EQ(last.read<std::int64_t>("contacts/id_j").data, (std::vector<std::int64_t>{1, -1, -1}));
  EXPECT_EQ(last.read<std::int32_t>("contacts/wall").data, (std::vector<std::int32_t>{-1, 0, 0}));
  auto normal = last.read<double>("contacts/normal");
  EXPECT_LT(normal(0, 0), 0.0);  // from id 0 (at +x) towards id 1
  auto fn = last.read<double>("contacts/fn");
  auto ov = last.read<double>("contacts/overlap");
  EXPECT_NEAR(fn(0), 5.5e8 * ov(0), 1e-6 * fn(0));
  // The floor carries both wall contacts' normal forces (downward).
  auto wf = last.read<double>("walls/force");
  EXPECT_NEAR(wf(0, 2), -(fn(1) + fn(2)), 1e-9 * fn(1));
}

// ------------------------------------------------------------------ the command

TEST(SceneCommand, ExamplesRun) {
  TempDir dir;
  for (const char* name : {"drop_on_floor.yaml", "two_spheres.yaml", "periodic_pure_shear.yaml"}) {
    SCOPED_TRACE(name);
    const std::string out = dir / (std::string(name) + ".h5");
    ASSERT_EQ(run_crushbox("scene '" + example(name) + "' -o '" + out + "' --threads 1", dir / "log"), 0)
        << read_bytes(dir / "log");
    const Scene s = load_scene(example(name));
    h5::File f = h5::File::open(out);
    EXPECT_EQ(f.root().group("frames").children().size(), output_steps(s.steps, s.output_every).size());
    EXPECT_EQ(f.root().attr_string("scene"), s.resolved.dump());
  }
  // The dropped sphere ends at rest on the floor, which carries its weight m·g.
  h5::File f = h5::File::open(dir / "drop_on_floor.yaml.h5");
  h5::Group frames = f.root().group("frames");
  h5::Group last = frames.group(frames.children().back());
  const double weight = last.read<double>("particles/m")(0) * 9.81;
  EXPECT_NEAR(last.read<double>("walls/force")(0, 2), -weight, 1e-3 * weight);
  EXPECT_LT(last.attr_double("kinetic_energy"), 1e-15);
}

// Provenance names the commit the binary was built from (stamped at build time, so a
// rebuild after a commit without reconfiguring cannot leave an older commit in the files).
TEST(SceneCommand, ProvenanceNamesTheCheckedOutCommit) {
  const std::string git = std::string("git -C '") + CRUSHBOX_SOURCE_DIR + "' rev-parse --short=12 HEAD 2>/dev/null";
  std::string head;
  if (FILE* p = popen(git.c_str(), "r")) {
    char buf[64] = {};
    if (fgets(buf, sizeof buf, p)) head = buf;
    pclose(p);
  }
  while (!head.empty() && (head.back() == '\n' || head.back() == '\r')) head.pop_back();
  if (head.size() != 12) GTEST_SKIP() << "not a git checkout";
  TempDir dir;
  const std::string out = dir / "two.h5";
  ASSERT_EQ(run_crushbox("scene '" + example("two_spheres.yaml") + "' -o '" + out + "' --threads 1", dir / "log"), 0)
      << read_bytes(dir / "log");
  const std::string recorded = h5::File::open(out).root().attr_string("crushbox_git_commit");
  // "-dirty" is allowed: the engine sources may be edited while the tests run.
  EXPECT_TRUE(recorded == head || recorded == head + "-dirty") << recorded << " vs HEAD " << head;
}

TEST(SceneCommand, BadSceneExitsTwoAndWritesNothing) {
  TempDir dir;
  write_text(dir / "bad.yaml", kMinimal + "contact: {kn: -1}\n");
  const std::string out = dir / "out.h5";
  EXPECT_EQ(run_crushbox("scene '" + dir / "bad.yaml" + "' -o '" + out + "'", dir / "log"), 2);
  EXPECT_NE(read_bytes(dir / "log").find("bad.yaml:6: contact.kn: must be > 0"), std::string::npos)
      << read_bytes(dir / "log");
  EXPECT_EQ(run_crushbox("scene '" + dir / "missing.yaml" + "' -o '" + out + "'", dir / "log"), 2);
  EXPECT_EQ(run_crushbox("scene '" + example("two_spheres.yaml") + "' -o '" + dir / "no/such/dir/out.h5" + "'",
                         dir / "log"),
            2);
  EXPECT_EQ(run_crushbox("scene '" + example("two_spheres.yaml") + "'", dir / "log"), 2);  // no -o
  fs::remove(dir / "log");
  EXPECT_EQ(dir.entries(), 1u);  // bad.yaml only: no output, no temporary
}

TEST(SceneRun, FailureMidRunLeavesNothing) {
  // Frame 0 is written, then the first step throws (the neighbour grid rejects a
  // periodic box shrunk behind the parser's back): neither the output nor the temporary
  // may remain.
  Scene s = parse_scene(kMinimal + "periodic: {axes: [x], lo: [-0.01, 0, 0], hi: [0.01, 0, 0]}\n", "t.yaml");
  s.sim.domain.hi0.x() = -0.009;
  TempDir dir;
  EXPECT_THROW(run::run_scene(s, dir / "out.h5"), std::runtime_error);
  EXPECT_EQ(dir.entries(), 0u);
}

TEST(SceneRun, ReplacesAnExistingOutput) {
  TempDir dir;
  write_text(dir / "out.h5", "old");
  Scene s = parse_scene(kMinimal, "t.yaml");
  run::run_scene(s, dir / "out.h5");
  EXPECT_EQ(dir.entries(), 1u);
  EXPECT_EQ(h5::File::open(dir / "out.h5").root().group("frames").children().size(), 3u);
}

TEST(SceneCommand, ThreadCountDoesNotChangeBytes) {
  TempDir dir;
  // The periodic example, shortened (a 2-thread run is slow on a loaded machine).
  std::string text = read_bytes(example("periodic_pure_shear.yaml"));
  for (auto [from, to] : {std::pair<std::string, std::string>{"steps: 40000", "steps: 8000"},
                          {"output_every: 4000", "output_every: 800"}}) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const std::string scene = dir / "scene.yaml";
  write_text(scene, text);
  ASSERT_EQ(run_crushbox("scene '" + scene + "' -o '" + dir / "t1.h5" + "' --threads 1", dir / "log"), 0);
  ASSERT_EQ(run_crushbox("scene '" + scene + "' -o '" + dir / "t2.h5" + "' --threads 2", dir / "log"), 0);
  const std::string a = read_bytes(dir / "t1.h5"), b = read_bytes(dir / "t2.h5");
  ASSERT_GT(a.size(), 0u);
  EXPECT_TRUE(a == b) << "files differ";
  // The scene has contacts in its frames, so the comparison covers them.
  h5::File f = h5::File::open(dir / "t1.h5");
  EXPECT_GT(f.root().group("frames").group("000005").read<double>("contacts/fn").data.size(), 10u);
}
