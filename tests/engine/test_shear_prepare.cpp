// `crushbox prepare` on the small smoke specimen (config/test/smoke.yaml): the specimen
// reaches the target axial stress and an unbalanced-force ratio below 1e-5. Its state
// file is the fixture the shear tests start from (ctest fixture `shear_state`).
#include <nlohmann/json.hpp>

#include "crushbox/io/hdf5.hpp"
#include "shear_test_support.hpp"

using namespace shear_test;
using namespace crushbox;

TEST(ShearPrepare, ConsolidationReachesTargetStressAndRatio) {
  fs::create_directories(SHEAR_FIXTURE_DIR);
  const std::string state = fixture("state.h5");
  fs::remove(state);
  ASSERT_EQ(run_crushbox("prepare '" + source("config/test/smoke.yaml") + "' -o '" + state + "' --threads 1",
                     fixture("prepare.log")),
            0)
      << read_bytes(fixture("prepare.log"));
  h5::File f = h5::File::open(state);
  EXPECT_EQ(f.root().attr_string("format"), "crushbox.shear_state");
  const h5::Group c = f.root().group("consolidation");
  const double sigma = c.attr_double("axial_stress"), ufr = c.attr_double("unbalanced_force_ratio");
  std::printf("[measured] consolidation: %lld steps, %.4f s simulated, porosity %.4f, coordination %.3f, ufr %.3e, "
              "axial stress %.2f kPa\n",
              static_cast<long long>(c.attr_int64("steps")), c.attr_double("time"), c.attr_double("porosity"),
              c.attr_double("coordination"), ufr, sigma * 1e-3);
  EXPECT_LT(ufr, 1e-5);
  EXPECT_NEAR(sigma, 150e3, 0.005 * 150e3);
  EXPECT_GT(c.attr_double("porosity"), 0.36);
  EXPECT_LT(c.attr_double("porosity"), 0.6);
  // This half-scale box (5.6 diameters high) jams above H with the calibrated compaction
  // friction: the jam guard (compression.jam_stress_factor) must end the compression inside
  // the 5 mm ramp instead of squeezing the packing to H, and say so.
  const nlohmann::json cfg = nlohmann::json::parse(f.root().attr_string("config"));
  const double H = cfg["box"]["height_mm"].get<double>() * 1e-3;
  const double ramp = cfg["compression"]["ramp_mm"].get<double>() * 1e-3;
  const double h_end = c.attr_double("compression_end_height");
  EXPECT_GT(h_end, H);
  EXPECT_LT(h_end, H + ramp);
  EXPECT_GT(c.attr_double("porosity"), c.attr_double("target_porosity"));
  EXPECT_NE(read_bytes(fixture("prepare.log")).find("jammed above the box height"), std::string::npos);
  // nobody escaped during preparation
  const auto out = f.root().group("prepare_series").read<std::int64_t>("outside").data;
  for (auto o : out) EXPECT_EQ(o, 0);
  EXPECT_TRUE(f.root().has("provenance"));
  EXPECT_FALSE(fs::exists(state + ".ckpt.h5"));
}

// The platen leaves a jammed packing at the start of consolidation and has to find it again
// without ringing (docs/shear.md, "Servo", has the failure this guards against and the
// steps it takes now; the bound leaves a factor ~4).
TEST(ShearPrepare, ServoSettlesAfterThePlatenLostContact) {
  fs::create_directories(SHEAR_FIXTURE_DIR);
  const std::string state = fixture("servo_recontact.h5");
  fs::remove(state);
  ASSERT_EQ(run_crushbox("prepare '" + source("config/test/servo_recontact.yaml") + "' -o '" + state + "' --threads 1",
                         fixture("servo_recontact.log")),
            0)
      << read_bytes(fixture("servo_recontact.log"));
  h5::File f = h5::File::open(state);
  const h5::Group s = f.root().group("prepare_series");
  const auto stage = s.read<std::int32_t>("stage").data;
  const auto pc = s.read<std::int64_t>("platen_contacts").data;
  const auto step = s.read<std::int64_t>("step").data;
  std::size_t first = stage.size(), recontact = stage.size();
  for (std::size_t k = 0; k < stage.size(); ++k) {
    if (stage[k] != 1) continue;  // consolidate
    if (first == stage.size()) first = k;
    if (pc[k] > 0 && recontact == stage.size()) recontact = k;
  }
  ASSERT_LT(first, stage.size());
  ASSERT_LT(recontact, stage.size());
  const std::int64_t steps = f.root().group("consolidation").attr_int64("steps") - step[first];
  std::printf("[measured] consolidation after the jam: %lld steps\n", static_cast<long long>(steps));
  EXPECT_LT(steps, 200000);
  // once back on the specimen, the platen stays on it at every check
  for (std::size_t k = recontact; k < stage.size(); ++k) {
    if (stage[k] == 1) {
      EXPECT_GT(pc[k], 0) << "platen clear at step " << step[k];
    }
  }
}
