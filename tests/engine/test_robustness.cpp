// Hostile input and failing output, end to end through the built crushbox: a
// full disk, an output path that is a directory, corrupt state files, state files of an
// older or a newer format version, a checkpoint of the other command, a changed key on
// --resume, an instability before the first forced rebuild. Every case must end with exit status 2 (bad input) or 1 (failed write or run),
// a message naming the file and the key or dataset, no signal and no half-written output.
#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "crushbox/io/hdf5.hpp"
#include "crushbox/io/shear_config.hpp"
#include "crushbox/io/shear_state.hpp"
#include "shear_test_support.hpp"
#include "tmpfs_support.hpp"

using namespace shear_test;
using namespace crushbox;

namespace {

struct Dir {
  std::string path;
  explicit Dir(const std::string& name) : path(fixture("robust_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  std::string operator/(const std::string& n) const { return path + "/" + n; }
};

bool contains(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// The smoke specimen's config (config/test/smoke.yaml) with other shear, output and run keys:
// those do not enter the consolidated state, so the fixture state fits it.
std::string smoke_config(const std::string& extra_shear, const std::string& output, const std::string& run,
                         const std::string& displacement_mm = "0.5", const std::string& rebuild_every = "2000") {
  return "description: smoke test, half-scale box\nseed: 7\naxial_stress_kPa: 150\nbox:\n  width_mm: 44\n  height_mm: 28\nshear:\n  displacement_mm: " +
         displacement_mm + "\n" + extra_shear + "output:\n" + output + "run:\n  rebuild_every_steps: " +
         rebuild_every + "\n" + run;
}
const std::string kSmokeOutput = "  series_every_mm: 0.05\n  snapshots_mm: [0, 0.25, 0.5]\n";

// Writes until the file system is full, so that the next write fails with ENOSPC.
void fill_up(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::setvbuf(f, nullptr, _IONBF, 0);
  const std::string block(4096, 'x');
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size()) {
  }
  std::fwrite(block.data(), 1, 1, f);  // the last partial block
  std::fclose(f);
}

// In-place edits of a copied state file with the HDF5 C API (the crushbox layer writes
// whole files only).
struct H5Edit {
  hid_t f;
  explicit H5Edit(const std::string& path) : f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    EXPECT_GE(f, 0) << path;
  }
  ~H5Edit() { H5Fclose(f); }
  template <class T>
  void replace(const std::string& dset, const std::vector<T>& v, hid_t file_type, hid_t mem_type) {
    ASSERT_GE(H5Ldelete(f, dset.c_str(), H5P_DEFAULT), 0) << dset;
    write(dset, v, file_type, mem_type);
  }
  template <class T>
  void write(const std::string& dset, const std::vector<T>& v, hid_t file_type, hid_t mem_type) {
    const hsize_t n = v.size();
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t d = H5Dcreate2(f, dset.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(d, 0) << dset;
    if (n > 0) {
      EXPECT_GE(H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0);
    }
    H5Dclose(d);
    H5Sclose(space);
  }
  // Deleted and created again: HDF5 1.10 cannot write an attribute opened by name from
  // dense attribute storage ("can't locate open attribute").
  void set_int(const std::string& obj, const std::string& name, std::int64_t value) {
    ASSERT_GE(H5Adelete_by_name(f, obj.c_str(), name.c_str(), H5P_DEFAULT), 0) << obj << " " << name;
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a =
        H5Acreate_by_name(f, obj.c_str(), name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(a, 0) << obj << " " << name;
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_INT64, &value), 0);
    H5Aclose(a);
    H5Sclose(space);
  }
  void remove_attr(const std::string& obj, const std::string& name) {
    EXPECT_GE(H5Adelete_by_name(f, obj.c_str(), name.c_str(), H5P_DEFAULT), 0) << obj << " " << name;
  }
  void remove(const std::string& path) { EXPECT_GE(H5Ldelete(f, path.c_str(), H5P_DEFAULT), 0) << path; }
  void add_group(const std::string& path) {
    const hid_t g = H5Gcreate2(f, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(g, 0) << path;
    H5Gclose(g);
  }
  void add_int(const std::string& obj, const std::string& name, std::int64_t value) {
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a =
        H5Acreate_by_name(f, obj.c_str(), name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(a, 0) << obj << " " << name;
    EXPECT_GE(H5Awrite(a, H5T_NATIVE_INT64, &value), 0);
    H5Aclose(a);
    H5Sclose(space);
  }
  void set_string(const std::string& obj, const std::string& name, const std::string& value) {
    H5Adelete_by_name(f, obj.c_str(), name.c_str(), H5P_DEFAULT);
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, value.size());
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate_by_name(f, obj.c_str(), name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(a, 0);
    EXPECT_GE(H5Awrite(a, t, value.data()), 0);
    H5Aclose(a);
    H5Sclose(space);
    H5Tclose(t);
  }
};

// `crushbox <args>` that cannot write `path` on a full disk: exit status 1 (not a signal),
// the path and the cause in the message.
void expect_disk_full(const std::string& args, const Dir& d, const std::string& path) {
  EXPECT_EQ(run_crushbox(args, d / "log"), 1);
  const std::string log = read_bytes(d / "log");
  EXPECT_TRUE(contains(log, path + ": cannot write")) << log;
  EXPECT_TRUE(contains(log, "No space left on device")) << log;
}

std::size_t fixture_particles() {
  h5::File f = h5::File::open(fixture("state.h5"));
  return f.root().group("state/particles").read<double>("r").data.size();
}

// A copy of the fixture state, edited by `edit`.
template <class Edit>
std::string edited_state(const Dir& d, const std::string& name, Edit edit) {
  const std::string p = d / name;
  fs::copy_file(fixture("state.h5"), p, fs::copy_options::overwrite_existing);
  {
    H5Edit e(p);
    edit(e);
  }
  return p;
}

}  // namespace

// ------------------------------------------------------------------ a full disk (item 1)

TEST(DiskFull, SceneExitsOneNamingThePathAndTheCause) {
  TinyTmpfs mnt;
  SKIP_UNLESS_MOUNTED(mnt);
  const Dir d("disk_scene");
  const std::string out = mnt / "drop.h5";  // this scene's output is larger than 64 KiB
  expect_disk_full("scene '" + source("examples/scenes/drop_on_floor.yaml") + "' -o '" + out + "'", d, out);
  EXPECT_EQ(mnt.listing(), "") << "no output and no temporary";
}

TEST(DiskFull, ConfigOutputExitsOneNamingThePathAndTheCause) {
  TinyTmpfs mnt;
  SKIP_UNLESS_MOUNTED(mnt);
  const Dir d("disk_config");
  fill_up(mnt / "filler");
  const std::string out = mnt / "resolved.json";
  expect_disk_full("config '" + source("config/test/smoke.yaml") + "' -o '" + out + "'", d, out);
  EXPECT_EQ(mnt.listing(), "filler ");
}

TEST(DiskFull, PrepareCheckpointExitsOne) {
  TinyTmpfs mnt;
  SKIP_UNLESS_MOUNTED(mnt);
  const Dir d("disk_prepare");
  std::ofstream(d / "run.yaml") << smoke_config("", kSmokeOutput, "  checkpoint_interval_s: 0\n");
  const std::string out = mnt / "state.h5";  // a checkpoint of ~450 particles is larger than 64 KiB
  expect_disk_full("prepare '" + (d / "run.yaml") + "' -o '" + out + "' --threads 1", d, out + ".ckpt.h5");
  EXPECT_EQ(mnt.listing(), "");
}

TEST(DiskFull, ShearCheckpointFailsAndTheEarlierOneIsIntact) {
  // Room for the earlier checkpoint (a copy of a real state file) and 16 KiB: the new
  // checkpoint's file can be created, its contents do not fit.
  const auto size_kib = fs::file_size(fixture("state.h5")) / 1024 + 64;
  TinyTmpfs mnt(std::to_string(size_kib) + "k");
  SKIP_UNLESS_MOUNTED(mnt);
  const Dir d("disk_shear_ckpt");
  std::ofstream(d / "run.yaml") << smoke_config("", kSmokeOutput, "  checkpoint_interval_s: 0\n");
  const std::string out = mnt / "result.h5", ckpt = out + ".ckpt.h5";
  fs::copy_file(fixture("state.h5"), ckpt);
  const std::string before = read_bytes(ckpt);
  fill_up(mnt / "filler");
  fs::resize_file(mnt / "filler", fs::file_size(mnt / "filler") - 16384);
  expect_disk_full("shear '" + (d / "run.yaml") + "' --state '" + fixture("state.h5") + "' -o '" + out + "' --threads 1",
                   d, ckpt);
  EXPECT_EQ(mnt.listing().find(".tmp-"), std::string::npos) << mnt.listing();
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(read_bytes(ckpt) == before) << "the earlier checkpoint was changed";
}

TEST(DiskFull, ShearResultExitsOne) {
  TinyTmpfs mnt;
  SKIP_UNLESS_MOUNTED(mnt);
  const Dir d("disk_result");
  std::ofstream(d / "run.yaml") << smoke_config("", "  series_every_mm: 0.005\n  snapshots_mm: [0, 0.02]\n", "", "0.02");
  const std::string out = mnt / "result.h5";
  expect_disk_full("shear '" + (d / "run.yaml") + "' --state '" + fixture("state.h5") + "' -o '" + out + "' --threads 1",
                   d, out);
  EXPECT_EQ(mnt.listing(), "");
}

// ------------------------------------------------------------------ output onto a directory (item 2)

TEST(Output, ConfigOntoADirectoryFailsNamingIt) {
  const Dir d("config_dir");
  const std::string out = d / "taken";
  fs::create_directories(out);
  EXPECT_EQ(run_crushbox("config '" + source("config/test/smoke.yaml") + "' -o '" + out + "'", d / "log"), 1);
  const std::string log = read_bytes(d / "log");
  EXPECT_TRUE(contains(log, out + ": cannot rename the temporary into place")) << log;
  EXPECT_TRUE(contains(log, "Is a directory")) << log;
  EXPECT_TRUE(fs::is_empty(out));
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(d.path)) files += e.path().filename() != "log" && e.path().filename() != "taken";
  EXPECT_EQ(files, 0u) << "the temporary is left";
}

// ------------------------------------------------------------------ corrupt state files (item 5)

TEST(CorruptState, EveryDatasetIsCheckedAndNamed) {
  const Dir d("corrupt");
  const std::size_t n = fixture_particles();
  struct Case {
    std::string name, expect;
    std::function<void(H5Edit&)> edit;
  };
  const std::vector<Case> cases = {
      {"short_crush_events.h5", "/state/crush_events: has shape (2), expected (4)",
       [](H5Edit& e) { e.replace<std::int64_t>("/state/crush_events", {0, 0}, H5T_STD_I64LE, H5T_NATIVE_INT64); }},
      {"short_radius.h5", "/state/particles/r: has shape (" + std::to_string(n - 1) + "), expected (" +
                              std::to_string(n) + ")",
       [n](H5Edit& e) {
         e.replace<double>("/state/particles/r", std::vector<double>(n - 1, 0.0025), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
       }},
      {"float_ids.h5", "/state/particles/id: is a floating-point dataset, expected integers",
       [n](H5Edit& e) {
         std::vector<double> ids(n);
         for (std::size_t k = 0; k < n; ++k) ids[k] = static_cast<double>(k);
         e.replace<double>("/state/particles/id", ids, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
       }},
      {"zero_radius.h5", "/state/particles/r: row 3: radius 0.000000 must be > 0",
       [n](H5Edit& e) {
         std::vector<double> r(n, 0.0025);
         r[3] = 0.0;
         e.replace<double>("/state/particles/r", r, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
       }},
      {"short_series.h5", "/series: attribute 'rows'",
       [](H5Edit& e) { e.set_int("/series", "rows", -5); }},
      {"bad_json.h5", "attribute 'config': not valid JSON",
       [](H5Edit& e) { e.set_string("/", "config", "{\"seed\": 7,"); }},
  };
  // A short shear: a state read without these checks then ends quickly too.
  std::ofstream(d / "run.yaml") << smoke_config("", "  series_every_mm: 0.01\n  snapshots_mm: [0, 0.02]\n", "", "0.02");
  for (const Case& c : cases) {
    const std::string state = edited_state(d, c.name, c.edit), out = d / ("out_" + c.name);
    EXPECT_EQ(run_crushbox("shear '" + (d / "run.yaml") + "' --state '" + state + "' -o '" + out + "' --threads 1",
                           d / "log"),
              2)
        << c.name << ": " << read_bytes(d / "log");
    const std::string log = read_bytes(d / "log");
    EXPECT_TRUE(contains(log, state + ": " + c.expect) || contains(log, state + ": attribute")) << c.name << ": " << log;
    EXPECT_TRUE(contains(log, c.expect)) << c.name << ": " << log;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

// ------------------------------------------------------------------ format versions

namespace {

// The items version 1 added along the way (docs/shear.md, "Format versions") that a prepared
// state holds: a version-1 file may lack any of them. The state is set to the shear stage so
// that the stress history, which only a shear-stage state holds, is one of them.
struct LaterItem {
  std::string object, attr;  // attr empty: the object itself (a group or dataset)
};
const std::vector<LaterItem> kLaterItems = {
    {"/state", "compression_end_height"}, {"/state", "wall_work"}, {"/state", "damping_work"},
    {"/state", "shear_start_mass"}, {"/state", "shear_start_volume"}, {"/state", "growth_steps"},
    {"/state/crush_table", ""}, {"/state/growing", ""}, {"/state/stress_history", ""},
    {"/prepare_series/wall_work", ""}, {"/prepare_series/damping_work", ""},
    {"/prepare_series/shear_stress_lower_box", ""},
};

// The fixture state at the shear stage, with a stress history the way a shear writes one, and
// at `version`; without `drop` (all of kLaterItems if `drop_all`).
std::string versioned_state(const Dir& d, const std::string& name, std::int64_t version, bool drop_all,
                            const LaterItem* drop = nullptr) {
  return edited_state(d, name, [&](H5Edit& e) {
    e.set_int("/", "format_version", version);
    e.set_int("/state", "stage", static_cast<std::int64_t>(shear::Stage::shear));
    e.add_group("/state/stress_history");  // empty: a record begun at step 0
    e.add_int("/state/stress_history", "first_step", 0);
    e.write<std::int64_t>("/state/stress_history/id", {}, H5T_STD_I64LE, H5T_NATIVE_INT64);
    e.write<double>("/state/stress_history/diameter", {}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
    e.write<double>("/state/stress_history/q_max", {}, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
    for (const LaterItem& it : kLaterItems) {
      if (!drop_all && &it != drop) continue;
      if (it.attr.empty()) e.remove(it.object);
      else e.remove_attr(it.object, it.attr);
    }
  });
}

LoadedShearConfig smoke() { return load_shear_config(source("config/test/smoke.yaml")); }

std::string state_error(const std::string& path) {
  shear::Apparatus a(smoke().cfg);
  try {
    read_shear_state(path, a);
  } catch (const StateError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FormatVersion, AStateIsWrittenAtTheCurrentVersionAndReadBack) {
  h5::File f = h5::File::open(fixture("state.h5"));
  EXPECT_EQ(f.root().attr_int64("format_version"), kShearFormatVersion);
  shear::Apparatus a(smoke().cfg);
  read_shear_state(fixture("state.h5"), a);
  EXPECT_EQ(a.stage, shear::Stage::consolidated);
  EXPECT_EQ(a.compression_end_height, f.root().group("state").attr_double("compression_end_height"));
  EXPECT_GT(a.compression_end_height, a.cfg.box_height) << "the smoke specimen jams above H";
}

// A version-1 file may lack what version 1 added along the way: read with what the engine of
// before assumed. The same file at the current version is refused, naming the missing item.
TEST(FormatVersion, AVersionOneStateWithoutTheLaterItemsIsRead) {
  const Dir d("format_v1");
  const std::string old = versioned_state(d, "v1.h5", 1, true);
  shear::Apparatus a(smoke().cfg);
  read_shear_state(old, a);
  EXPECT_EQ(a.stage, shear::Stage::shear);
  EXPECT_EQ(a.compression_end_height, a.cfg.box_height);
  EXPECT_EQ(a.wall_work, 0.0);
  EXPECT_EQ(a.shear_start_volume, 0.0);
  EXPECT_EQ(a.fragmentation.params.growth_steps, shear::growth_steps_for(a.cfg.growth_time, a.sim.params.dt));
  EXPECT_TRUE(a.fragmentation.events.empty());
  ASSERT_TRUE(a.stress_history.active());
  EXPECT_EQ(a.stress_history.first_step, a.sim.step_count()) << "the record starts at the checkpoint";
  EXPECT_EQ(a.stress_history.id.size(), static_cast<std::size_t>(a.consolidation.particles));
  ASSERT_FALSE(a.prepare_series.empty());
  for (const auto& r : a.prepare_series) EXPECT_EQ(r.wall_work, 0.0);

  // with every item, a version-1 file is read as the current version is
  const std::string full = versioned_state(d, "v1_full.h5", 1, false);
  shear::Apparatus b(smoke().cfg);
  read_shear_state(full, b);
  EXPECT_GT(b.compression_end_height, b.cfg.box_height);
  EXPECT_EQ(b.stress_history.first_step, 0);

  // each item alone: optional at version 1, required at the current version
  for (const LaterItem& it : kLaterItems) {
    const std::string name = it.object + (it.attr.empty() ? "" : "@" + it.attr);
    std::string file = "without" + name + ".h5";
    std::replace(file.begin(), file.end(), '/', '_');
    EXPECT_EQ(state_error(versioned_state(d, "v1_" + file, 1, false, &it)), "") << name;
    const std::string p = versioned_state(d, "v2_" + file, kShearFormatVersion, false, &it);
    const std::string err = state_error(p);
    EXPECT_EQ(err.rfind(p + ": ", 0), 0u) << name << ": " << err;
    const std::string missing =
        it.attr.empty() ? it.object + ": no such" : it.object + ": no attribute '" + it.attr + "'";
    EXPECT_TRUE(contains(err, missing)) << name << ": " << err;
  }
}

TEST(FormatVersion, ANewerOrNoVersionIsRefusedNamingTheFileAndTheAttribute) {
  const Dir d("format_new");
  const std::string newer = edited_state(d, "v_next.h5", [](H5Edit& e) {
    e.set_int("/", "format_version", kShearFormatVersion + 1);
  });
  const std::string expect = newer + ": attribute 'format_version' = " + std::to_string(kShearFormatVersion + 1) +
                             ": written by a newer engine";
  EXPECT_TRUE(contains(state_error(newer), expect)) << state_error(newer);
  EXPECT_THROW(read_state_config(newer), StateError);
  EXPECT_THROW(read_state_stage(newer), StateError);
  const std::string zero = edited_state(d, "v0.h5", [](H5Edit& e) { e.set_int("/", "format_version", 0); });
  EXPECT_TRUE(contains(state_error(zero), zero + ": attribute 'format_version' = 0 is not a version"))
      << state_error(zero);
  const std::string none = edited_state(d, "none.h5", [](H5Edit& e) { e.remove_attr("/", "format_version"); });
  EXPECT_TRUE(contains(state_error(none), none + ": no attribute 'format_version'")) << state_error(none);

  // the command line: exit status 2, the message, nothing written
  const std::string out = d / "result.h5";
  EXPECT_EQ(run_crushbox("shear '" + source("config/test/smoke.yaml") + "' --state '" + newer + "' -o '" + out + "'",
                         d / "log"),
            2);
  const std::string log = read_bytes(d / "log");
  EXPECT_TRUE(contains(log, expect)) << log;
  EXPECT_FALSE(fs::exists(out));
}

// ------------------------------------------------------------------ --resume (items 6, 9)

namespace {

// `crushbox <command> … -o OUT --resume` with a checkpoint OUT.ckpt.h5 saved at `stage`:
// refused, exit 2, the message after the checkpoint's path is `expect`, nothing written.
void expect_checkpoint_refused(const std::string& dir, const std::string& command, const std::string& out_name,
                               std::int64_t stage, const std::string& expect) {
  const Dir d(dir);
  const std::string out = d / out_name;
  edited_state(d, out_name + ".ckpt.h5", [stage](H5Edit& e) { e.set_int("/state", "stage", stage); });
  const std::string state = command == "shear" ? " --state '" + fixture("state.h5") + "'" : "";
  EXPECT_EQ(run_crushbox(command + " '" + source("config/test/smoke.yaml") + "'" + state + " -o '" + out + "' --resume",
                         d / "log"),
            2);
  const std::string log = read_bytes(d / "log");
  EXPECT_TRUE(contains(log, out + ".ckpt.h5: " + expect)) << log;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

// What a killed `crushbox prepare -o result.h5` leaves: a checkpoint of stage compress.
TEST(Resume, ShearRefusesAPrepareCheckpoint) {
  expect_checkpoint_refused("resume_prepare_ckpt", "shear", "result.h5", 0,
                            "a checkpoint of stage compress, which `crushbox shear` does not run");
}

TEST(Resume, PrepareRefusesAShearCheckpoint) {
  expect_checkpoint_refused("resume_shear_ckpt", "prepare", "state.h5", 3,
                            "a checkpoint of stage shear, which `crushbox prepare` does not run");
}

TEST(Resume, AChangedKeyIsNamedWithBothValues) {
  const Dir d("resume_changed");
  const std::string out = d / "result.h5";
  edited_state(d, "result.h5.ckpt.h5", [](H5Edit& e) { e.set_int("/state", "stage", 3); });
  std::ofstream(d / "run.yaml") << smoke_config("  velocity_mm_s: 25\n", kSmokeOutput, "");
  EXPECT_EQ(run_crushbox("shear '" + (d / "run.yaml") + "' --state '" + fixture("state.h5") + "' -o '" + out +
                         "' --resume",
                     d / "log"),
            2);
  const std::string log = read_bytes(d / "log");
  EXPECT_TRUE(contains(log, "run.yaml: shear.velocity_mm_s: 50 in the checkpoint " + out + ".ckpt.h5, 25 in the config"))
      << log;
}

// ------------------------------------------------------------------ an early instability (item 7)

// At 20 m/s the upper box throws particles past run.instability_speed_m_s (10 m/s) long
// before the first forced rebuild (20000 steps): the state the shear started from is kept.
TEST(Unstable, BeforeTheFirstRebuildTheStartingStateIsKept) {
  const Dir d("unstable_early");
  std::ofstream(d / "run.yaml") << smoke_config("  velocity_mm_s: 20000\n", kSmokeOutput, "", "0.5", "20000");
  const std::string out = d / "result.h5", kept = out + ".lastgood.h5";
  EXPECT_EQ(run_crushbox("shear '" + (d / "run.yaml") + "' --state '" + fixture("state.h5") + "' -o '" + out +
                         "' --threads 1",
                     d / "log"),
            1);
  const std::string log = read_bytes(d / "log");
  ASSERT_TRUE(contains(log, "became unstable at step")) << log;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(kept)) << log;
  EXPECT_TRUE(contains(log, kept)) << log;
  h5::File f = h5::File::open(kept);
  const h5::Group st = f.root().group("state");
  EXPECT_EQ(st.attr_string("stage_name"), "shear");
  EXPECT_EQ(st.attr_int64("step"), st.attr_int64("shear_start_step")) << "the state the shear started from";
}
