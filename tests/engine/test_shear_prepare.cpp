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
