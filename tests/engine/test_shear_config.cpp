// Direct shear run configs (docs/shear.md): defaults, the particle count from the
// porosity, the gradation, and one test per class of input error (the message names the
// file, the line and the key path; `crushbox prepare` exits 2 and writes nothing).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "crushbox/io/shear_config.hpp"
#include "crushbox/shear/apparatus.hpp"

using namespace crushbox;
namespace fs = std::filesystem;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse_shear_config(text, "run.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string source(const std::string& rel) { return std::string(CRUSHBOX_SOURCE_DIR) + "/" + rel; }

}  // namespace

TEST(ShearConfig, DefaultsAreThePapersAndSpecs) {
  const LoadedShearConfig l = parse_shear_config("seed: 3\n", "run.yaml");
  const shear::ShearConfig& c = l.cfg;
  EXPECT_DOUBLE_EQ(c.box_width, 0.088);
  EXPECT_DOUBLE_EQ(c.box_height, 0.056);
  EXPECT_DOUBLE_EQ(c.porosity, 0.455);
  EXPECT_DOUBLE_EQ(c.diameter, 0.005);
  EXPECT_DOUBLE_EQ(c.axial_stress, 150e3);
  EXPECT_DOUBLE_EQ(c.contact.kn, 5.5e8);
  EXPECT_DOUBLE_EQ(c.contact.ks, 5.5e8);
  EXPECT_DOUBLE_EQ(c.contact.mu, 0.5);
  EXPECT_DOUBLE_EQ(c.contact.mu_roll, 0.1);
  EXPECT_DOUBLE_EQ(c.wall_friction, 0.0);
  EXPECT_DOUBLE_EQ(c.local_damping, 0.7);
  EXPECT_DOUBLE_EQ(c.shear_local_damping, 0.7);
  EXPECT_EQ(c.shear_damping_frame, shear::ShearDampingFrame::box_halves);
  EXPECT_DOUBLE_EQ(c.shear_contact_damping, 0.0);
  EXPECT_DOUBLE_EQ(c.dt_safety, 0.3);
  EXPECT_DOUBLE_EQ(c.shear_velocity, 0.05);
  EXPECT_DOUBLE_EQ(c.shear_displacement, 0.0176);
  EXPECT_DOUBLE_EQ(c.ufr_target, 1e-5);
  ASSERT_EQ(c.snapshots.size(), 3u);
  EXPECT_NEAR(c.snapshots[1], 0.0088, 1e-15);
  EXPECT_GE(c.flap_length, 0.020);
  // The resolved config is itself a valid config giving the same values.
  const LoadedShearConfig again = shear_config_from_json(l.resolved, "resolved");
  EXPECT_EQ(again.resolved, l.resolved);
  EXPECT_EQ(l.resolved["shear"]["velocity_mm_s"], 50.0);
}

TEST(ShearConfig, PaperSpecimenHas3611Spheres) {
  const LoadedShearConfig l = load_shear_config(source("config/runs/shear_150kPa.yaml"));
  shear::Apparatus a(l.cfg);
  a.generate_specimen();
  EXPECT_EQ(a.sim.particles.size(), 3611u);
  // placed without overlap inside the box plan, below the loose height
  const auto& P = a.sim.particles;
  for (std::size_t i = 0; i < P.size(); ++i) {
    EXPECT_LE(std::abs(P.x[i].x()) + P.r[i], 0.044 + 1e-12);
    EXPECT_GE(P.x[i].z() - P.r[i], 0.0);
  }
  double min_gap = 1.0;
  for (std::size_t i = 0; i < P.size(); ++i)
    for (std::size_t j = i + 1; j < P.size(); ++j)
      min_gap = std::min(min_gap, (P.x[i] - P.x[j]).norm() - P.r[i] - P.r[j]);
  EXPECT_GE(min_gap, 0.0);
  EXPECT_NEAR(1.0 - a.solid_volume() / (0.088 * 0.088 * a.loose_height()), 0.7, 1e-9);
}

TEST(ShearConfig, GradationIsHonoured) {
  const LoadedShearConfig l = load_shear_config(source("config/runs/validation_100kPa.yaml"));
  shear::Apparatus a(l.cfg);
  a.generate_specimen();
  const auto& g = a.gradation;
  ASSERT_EQ(g.size.size(), 8u);
  for (std::size_t k = 0; k < g.size.size(); ++k) {
    std::printf("[measured] sieve %5.1f mm: target %5.1f %%, generated %5.1f %%\n", g.size[k] * 1e3,
                100 * g.target_passing[k], 100 * g.generated_passing[k]);
    EXPECT_NEAR(g.generated_passing[k], g.target_passing[k], 0.01);
  }
  const double n = 1.0 - a.solid_volume() / (0.5 * 0.5 * 0.3);
  EXPECT_NEAR(n, 0.46, 0.002);
  std::printf("[measured] validation specimen: %zu particles, porosity %.4f\n", a.sim.particles.size(), n);
  EXPECT_GT(a.sim.particles.size(), 5000u);
}

// ------------------------------------------------------------------ errors name their key

TEST(ShearConfigErrors, UnknownKey) {
  const std::string e = error_of("box:\n  width_mm: 88\n  hieght_mm: 56\n");
  EXPECT_NE(e.find("run.yaml:3: box.hieght_mm: unknown key"), std::string::npos) << e;
}

TEST(ShearConfigErrors, WrongType) {
  const std::string e = error_of("seed: 1\naxial_stress_kPa: high\n");
  EXPECT_NE(e.find("run.yaml:2: axial_stress_kPa: expected a number"), std::string::npos) << e;
  const std::string e2 = error_of("consolidation:\n  max_steps: 1.5\n");
  EXPECT_NE(e2.find("run.yaml:2: consolidation.max_steps: expected an integer"), std::string::npos) << e2;
}

TEST(ShearConfigErrors, OutOfRange) {
  const std::string e = error_of("dynamics:\n  local_damping: 1.2\n");
  EXPECT_NE(e.find("run.yaml:2: dynamics.local_damping: must be in [0, 1)"), std::string::npos) << e;
  const std::string e2 = error_of("shear:\n  velocity_mm_s: -5\n");
  EXPECT_NE(e2.find("run.yaml:2: shear.velocity_mm_s: must be > 0"), std::string::npos) << e2;
  const std::string e4 = error_of("shear:\n  damping_frame: moving\n");
  EXPECT_NE(e4.find("run.yaml:2: shear.damping_frame: must be box_halves"), std::string::npos) << e4;
  const std::string e5 = error_of("shear:\n  contact_damping_ratio: 1.0\n");
  EXPECT_NE(e5.find("run.yaml:2: shear.contact_damping_ratio: must be in [0, 1)"), std::string::npos) << e5;
  const std::string e3 = error_of("output:\n  snapshots_mm: [0, 20]\n");
  EXPECT_NE(e3.find("run.yaml:2: output.snapshots_mm[1]: must be in [0, shear.displacement_mm]"), std::string::npos)
      << e3;
}

TEST(ShearConfigErrors, ParticleLargerThanTheBoxAllows) {
  const std::string e = error_of("specimen:\n  diameter_mm: 20\n");
  EXPECT_NE(e.find("run.yaml:2: specimen.diameter_mm: particle of 20"), std::string::npos) << e;
  EXPECT_NE(e.find("larger than the box allows"), std::string::npos) << e;
}

TEST(ShearConfigErrors, PorosityThatCannotBeReached) {
  const std::string e = error_of("specimen:\n  porosity: 0.30\n");
  EXPECT_NE(e.find("run.yaml:2: specimen.porosity: cannot be reached"), std::string::npos) << e;
  const std::string e2 = error_of("specimen:\n  loose_porosity: 0.5\n");
  EXPECT_NE(e2.find("run.yaml:2: specimen.loose_porosity: must be >= 0.62"), std::string::npos) << e2;
}

TEST(ShearConfigErrors, BadGradation) {
  const std::string e = error_of(
      "specimen:\n  gradation:\n    - {size_mm: 10, percent_passing: 0}\n    - {size_mm: 12, percent_passing: 90}\n");
  EXPECT_NE(e.find("specimen.gradation[1].percent_passing: the largest sieve must pass 100 %"), std::string::npos)
      << e;
  const std::string e2 = error_of("specimen:\n  diameter_mm: 5\n  gradation:\n    - {size_mm: 10, percent_passing: 0}\n"
                                  "    - {size_mm: 12, percent_passing: 100}\n");
  EXPECT_NE(e2.find("specimen.diameter_mm: give either diameter_mm or gradation"), std::string::npos) << e2;
}

TEST(ShearConfigErrors, YamlSyntaxAndDuplicates) {
  EXPECT_NE(error_of("box: [1, 2\n").find("YAML syntax error"), std::string::npos);
  const std::string e = error_of("seed: 1\nseed: 2\n");
  EXPECT_NE(e.find("seed: duplicate key"), std::string::npos) << e;
}

// A second document would be ignored without a word; a directory is not an empty config.
TEST(ShearConfigErrors, SecondDocumentAndDirectory) {
  EXPECT_EQ(error_of("seed: 7\n---\nseed: 8\n"),
            "run.yaml:3: a second YAML document starts here (after ---): the file must hold exactly one");
  EXPECT_EQ(error_of("seed: 7\n---\n").rfind("run.yaml:", 0), 0u);
  EXPECT_NE(error_of("seed: 7\n---\n").find("a second YAML document"), std::string::npos);
  EXPECT_EQ(error_of("---\nseed: 7\n"), "(no error)");  // one document with its start marker
  const fs::path dir = fs::temp_directory_path() / ("crushbox_cfg_dir_" + std::to_string(getpid()));
  fs::create_directories(dir);
  try {
    load_shear_config(dir.string());
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": is a directory, not a run config");
  }
  fs::remove_all(dir);
}

TEST(ShearCommand, BadConfigExitsTwoAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / ("crushbox_shear_cfg_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cfg = (dir / "bad.yaml").string(), out = (dir / "state.h5").string();
  std::ofstream(cfg) << "seed: 1\nspecimen:\n  porosity: 1.5\n";
  const std::string cmd = std::string("'") + CRUSHBOX_EXE + "' prepare '" + cfg + "' -o '" + out + "' >'" +
                          (dir / "log").string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 2);
  std::ifstream log(dir / "log");
  const std::string msg((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("bad.yaml:3: specimen.porosity: must be in (0, 1)"), std::string::npos) << msg;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.path().filename() != "bad.yaml" && e.path().filename() != "log";
  EXPECT_EQ(files, 0u);
  fs::remove_all(dir);
}

// `crushbox config` writes what a run would use (docs/parameters.md is built from it): the
// resolved JSON of the file, which parses back to the same values; bad input exits 2 naming
// the key and writes no output file.
TEST(ConfigCommand, WritesTheResolvedConfigOrNamesTheKey) {
  const fs::path dir = fs::temp_directory_path() / ("crushbox_config_cmd_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string good = (dir / "good.yaml").string(), bad = (dir / "bad.yaml").string();
  const std::string out = (dir / "resolved.json").string(), out_bad = (dir / "bad.json").string();
  std::ofstream(good) << "seed: 4\naxial_stress_kPa: 300\nshear:\n  damping_frame: absolute\n";
  std::ofstream(bad) << "seed: 1\nshear:\n  damping_frame: moving\n";
  auto run = [&](const std::string& cfg, const std::string& o) {
    const std::string cmd = std::string("'") + CRUSHBOX_EXE + "' config '" + cfg + "' -o '" + o + "' >'" +
                            (dir / "log").string() + "' 2>&1";
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  ASSERT_EQ(run(good, out), 0);
  std::ifstream in(out);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(in);
  EXPECT_EQ(j, load_shear_config(good).resolved);
  EXPECT_EQ(j["shear"]["damping_frame"], "absolute");
  EXPECT_EQ(j["axial_stress_kPa"], 300.0);
  EXPECT_EQ(run(bad, out_bad), 2);
  std::ifstream log(dir / "log");
  const std::string msg((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(msg.find("bad.yaml:3: shear.damping_frame: must be box_halves"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(out_bad));
  fs::remove_all(dir);
}

TEST(ShearConfig, CrushingDefaultsAndSeed) {
  const LoadedShearConfig l = parse_shear_config("seed: 9\ncrushing:\n  unbreakable: false\n  q0_MPa: 3.0\n", "run.yaml");
  const shear::ShearConfig& c = l.cfg;
  EXPECT_FALSE(c.unbreakable);
  EXPECT_DOUBLE_EQ(c.crushing.strength.q0, 3.0e6);
  EXPECT_DOUBLE_EQ(c.crushing.strength.m, 3.3);
  EXPECT_DOUBLE_EQ(c.crushing.strength.d0, 3.0e-3);
  EXPECT_DOUBLE_EQ(c.crushing.d_lim, 1.0e-3);
  EXPECT_FALSE(c.crushing.strength.deterministic);
  EXPECT_EQ(c.crushing.seed, 9u);  // the specimen seed unless given
  EXPECT_EQ(c.crushing.check_every, 1);
  EXPECT_TRUE(c.crushing.inertial_mass_scaling);
  EXPECT_DOUBLE_EQ(c.crushing.growth_stress_limit, 5.0 * c.axial_stress);
  EXPECT_DOUBLE_EQ(c.growth_time, 7.5e-3);  // crushing.growth_ms
  EXPECT_EQ(l.resolved["crushing"]["growth_ms"], 7.5);
  EXPECT_TRUE(parse_shear_config("seed: 3\n", "run.yaml").cfg.unbreakable);
  const LoadedShearConfig again = shear_config_from_json(l.resolved, "resolved");
  EXPECT_EQ(again.resolved, l.resolved);
  // The crushing keys do not take part in the prepare check: every group shears one state.
  EXPECT_EQ(prepare_mismatch(l.resolved, parse_shear_config("seed: 9\n", "run.yaml").resolved), "");
}

TEST(ShearConfigErrors, CrushingKeys) {
  EXPECT_NE(error_of("crushing:\n  q0: 3\n").find("run.yaml:2: crushing.q0: unknown key"), std::string::npos);
  EXPECT_NE(error_of("crushing:\n  unbreakable: maybe\n").find("run.yaml:2: crushing.unbreakable: expected true or false"),
            std::string::npos);
  EXPECT_NE(error_of("crushing:\n  q0_MPa: -1\n").find("run.yaml:2: crushing.q0_MPa: must be > 0"), std::string::npos);
  EXPECT_NE(error_of("crushing:\n  growth_ramp: cubic\n").find("crushing.growth_ramp: must be smoothstep or linear"),
            std::string::npos);
  EXPECT_NE(error_of("crushing:\n  growth_ms: 0\n").find("run.yaml:2: crushing.growth_ms: must be > 0 [ms]"),
            std::string::npos);
  // The retired step count is refused with what to write instead.
  const std::string e = error_of("crushing:\n  growth_steps: 100000\n");
  EXPECT_NE(e.find("run.yaml:2: crushing.growth_steps: no longer a key: use crushing.growth_ms"), std::string::npos)
      << e;
}

// crushing.growth_ms is a duration: the shear stage turns it into steps at its own dt.
// Contacts 4x stiffer halve dt (dt ∝ 1/√k) and double the steps; without inertial-mass
// scaling dt shrinks again at the start of shear, and the steps follow the final dt.
TEST(ShearConfig, GrowthStepsFollowTheTimeStep) {
  EXPECT_EQ(shear::growth_steps_for(7.5e-3, 7.5e-8), 100000);
  EXPECT_EQ(shear::growth_steps_for(0.375e-3, 7.53411356854439e-08), 4977);  // the smoke profile's
  EXPECT_EQ(shear::growth_steps_for(1e-12, 7.5e-8), 1);                      // at least one step
  const double duration = 3e-3;
  std::int64_t steps[2][2] = {};
  double dts[2][2] = {};
  for (int stiff = 0; stiff < 2; ++stiff)
    for (int scaling = 0; scaling < 2; ++scaling) {
      const std::string k = stiff ? "2.2e9" : "5.5e8";
      const LoadedShearConfig l = parse_shear_config(
          "seed: 2\nbox: {width_mm: 36, height_mm: 24}\ncontact: {kn_N_m: " + k + ", ks_N_m: " + k +
              "}\ncrushing: {unbreakable: false, growth_ms: 3.0, inertial_mass_scaling: " +
              (scaling ? "true" : "false") + "}\n",
          "run.yaml");
      shear::Apparatus a(l.cfg);
      a.generate_specimen();  // sets dt from the stiffness and the smallest particle
      const double dt_prepare = a.sim.params.dt;
      a.begin_shear();
      const double dt = a.sim.params.dt;
      if (scaling) EXPECT_EQ(dt, dt_prepare);
      else EXPECT_LT(dt, 0.5 * dt_prepare);
      steps[stiff][scaling] = a.fragmentation.params.growth_steps;
      dts[stiff][scaling] = dt;
      EXPECT_NEAR(static_cast<double>(steps[stiff][scaling]), duration / dt, 0.5 + 1e-9)
          << "kn " << k << ", inertial_mass_scaling " << scaling;
    }
  for (int scaling = 0; scaling < 2; ++scaling) {
    EXPECT_NEAR(dts[1][scaling], 0.5 * dts[0][scaling], 1e-12 * dts[0][scaling]);
    EXPECT_NEAR(static_cast<double>(steps[1][scaling]), 2.0 * static_cast<double>(steps[0][scaling]), 1.0);
  }
}

// contact.stiffness_scale softens kn and ks together; the time step grows as 1/sqrt(scale).
TEST(ShearConfig, StiffnessScaleSoftensTheContactAndLengthensTheStep) {
  auto dt_and_kn = [](const std::string& text) {
    shear::Apparatus a(parse_shear_config(text, "run.yaml").cfg);
    a.generate_specimen();
    return std::make_pair(a.sim.params.dt, a.sim.params.contact.kn);
  };
  const auto [dt1, kn1] = dt_and_kn("seed: 3\n");
  const auto [dt01, kn01] = dt_and_kn("seed: 3\ncontact: {stiffness_scale: 0.1}\n");
  EXPECT_DOUBLE_EQ(kn1, 5.5e8);
  EXPECT_DOUBLE_EQ(kn01, 5.5e7);
  EXPECT_NEAR(dt01 / dt1, std::sqrt(10.0), 1e-12);
  EXPECT_NE(error_of("contact: {stiffness_scale: 0}\n").find("contact.stiffness_scale"), std::string::npos);
  EXPECT_NE(error_of("contact: {stiffness_scale: 2}\n").find("must be in (0, 1]"), std::string::npos);
}

// A shear may soften a specimen prepared stiffer (the springs: test_shear_run): the step becomes
// the one a preparation at the run's scale takes; a run stiffer than its specimen is refused.
TEST(ShearConfig, SofteningAPreparedSpecimenTakesTheSofterStep) {
  shear::Apparatus stiff(parse_shear_config("seed: 3\n", "run.yaml").cfg);
  stiff.generate_specimen();
  shear::Apparatus soft(parse_shear_config("seed: 3\ncontact: {stiffness_scale: 0.1}\n", "run.yaml").cfg);
  soft.generate_specimen();
  const double dt_soft = soft.sim.params.dt;
  soft.set_params(stiff.sim.params.dt, soft.sim.params.skin);  // as read from a state prepared at 1
  soft.soften_prepared_contacts(1.0);
  EXPECT_NEAR(soft.sim.params.dt / dt_soft, 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(soft.sim.params.contact.kn, 5.5e7);
  EXPECT_EQ(soft.prepared_stiffness_scale, 1.0);
  try {
    soft.soften_prepared_contacts(0.05);
    ADD_FAILURE() << "a shear stiffer than its specimen was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("contact.stiffness_scale: 0.1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("stiffer than the 0.05"), std::string::npos) << e.what();
  }
}

// The key table (`crushbox keys`) and the parser are one: every key the resolved config
// holds is a row with a unit, a default, a source and a doc, and every row is resolved.
TEST(ShearConfig, TheKeyTableListsEveryResolvedKey) {
  const nlohmann::ordered_json keys = shear_config_keys();
  std::vector<std::string> listed;
  for (const auto& sec : keys)
    for (const auto& k : sec["keys"]) {
      listed.push_back(k["key"].get<std::string>());
      EXPECT_FALSE(k["unit"].get<std::string>().empty()) << k["key"];
      EXPECT_FALSE(k["default"].get<std::string>().empty()) << k["key"];
      EXPECT_FALSE(k["doc"].get<std::string>().empty()) << k["key"];
    }
  std::vector<std::string> resolved;
  auto collect = [&](const nlohmann::ordered_json& j) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.value().is_object())
        for (auto jt = it.value().begin(); jt != it.value().end(); ++jt) resolved.push_back(it.key() + "." + jt.key());
      else
        resolved.push_back(it.key());
    }
  };
  collect(parse_shear_config("seed: 1\n", "run.yaml").resolved);
  collect(parse_shear_config("specimen:\n  gradation:\n    - {size_mm: 4, percent_passing: 0}\n"
                             "    - {size_mm: 6, percent_passing: 100}\n",
                             "run.yaml")
              .resolved);
  std::sort(listed.begin(), listed.end());
  std::sort(resolved.begin(), resolved.end());
  resolved.erase(std::unique(resolved.begin(), resolved.end()), resolved.end());
  EXPECT_EQ(listed, resolved);
}

TEST(ShearConfig, DampingFrameIsAnEnumWrittenAsText) {
  EXPECT_EQ(parse_shear_config("shear: {damping_frame: absolute}\n", "run.yaml").cfg.shear_damping_frame,
            shear::ShearDampingFrame::absolute);
  EXPECT_EQ(parse_shear_config("shear: {damping_frame: box_halves}\n", "run.yaml").cfg.shear_damping_frame,
            shear::ShearDampingFrame::box_halves);
  EXPECT_NE(error_of("shear: {damping_frame: Absolute}\n").find("run.yaml:1: shear.damping_frame: must be box_halves"),
            std::string::npos);
  EXPECT_NE(error_of("shear: {damping_frame: [absolute]}\n").find("shear.damping_frame: expected a string"),
            std::string::npos);
}
