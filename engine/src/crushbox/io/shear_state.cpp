#include "crushbox/io/shear_state.hpp"
#include "crushbox/io/build_info.hpp"

#include <cmath>
#include <new>
#include <sstream>
#include <stdexcept>

#include "crushbox/io/hdf5.hpp"

namespace crushbox {

using json = nlohmann::ordered_json;
using namespace crushbox::shear;

namespace {

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> o;
  o.reserve(3 * v.size());
  for (const Vec3& x : v) o.insert(o.end(), {x.x(), x.y(), x.z()});
  return o;
}
std::vector<Vec3> unflat(const h5::Array<double>& a) {
  std::vector<Vec3> o(a.rows());
  for (std::size_t k = 0; k < a.rows(); ++k) o[k] = Vec3(a(k, 0), a(k, 1), a(k, 2));
  return o;
}

constexpr std::size_t kAnyRows = static_cast<std::size_t>(-1);

std::string shape_text(const std::vector<hsize_t>& shape) {
  std::string t = "(";
  for (std::size_t k = 0; k < shape.size(); ++k) t += (k ? ", " : "") + std::to_string(shape[k]);
  return t + ")";
}

// Dataset `name` of g read as T (h5 checks the element type), checked to hold `rows` rows
// (kAnyRows: any number) of `cols` values (0: a 1-D dataset). A state is read into
// vectors indexed by those counts, so a short dataset would otherwise be read past its end.
template <class T>
h5::Array<T> checked(const h5::Group& g, const std::string& name, std::size_t rows, std::size_t cols = 0) {
  const h5::Dataset d = g.dataset(name);
  const std::vector<hsize_t> shape = d.shape();
  const bool ok = shape.size() == (cols == 0 ? 1u : 2u) && (rows == kAnyRows || shape[0] == rows) &&
                  (cols == 0 || shape[1] == cols);
  if (!ok) {
    std::vector<hsize_t> want;
    if (rows != kAnyRows) want.push_back(rows);
    if (cols != 0) want.push_back(cols);
    throw StateError(d.file_name() + ": " + d.path() + ": has shape " + shape_text(shape) + ", expected " +
                     (rows == kAnyRows ? "(n" + std::string(cols ? ", " + std::to_string(cols) : "") + ")"
                                       : shape_text(want)));
  }
  return d.read<T>();
}
template <class T>
std::vector<T> column(const h5::Group& g, const std::string& name, std::size_t rows) {
  return checked<T>(g, name, rows).data;
}
std::vector<Vec3> vectors(const h5::Group& g, const std::string& name, std::size_t rows) {
  return unflat(checked<double>(g, name, rows, 3));
}
// Whether a file of `version` lacks an item that version 1 added along the way (`present`:
// whether the file has it). Only a version-1 file may; the caller then takes what the engine
// of before assumed. From kVersionCompleteLayout on the item is read like any other, so a
// missing one is an error naming it.
bool lacks_v1_item(std::int64_t version, bool present) { return version < kVersionCompleteLayout && !present; }

// A row count stored as an attribute (series, crush table, snapshots).
std::size_t count_attr(const h5::Group& g, const char* name) {
  const std::int64_t n = g.attr_int64(name);
  if (n < 0) throw StateError(g.file_name() + ": " + g.path() + ": attribute '" + name + "' is negative");
  return static_cast<std::size_t>(n);
}

void write_header(h5::Group& root, const char* format, const json& config) {
  root.set_attr("format", format);
  root.set_attr("format_version", kShearFormatVersion);
  root.set_attr("crushbox_version", CRUSHBOX_VERSION);
  root.set_attr("crushbox_git_commit", git_commit());
  root.set_attr("units", "SI: m, kg, s, N, N*m, Pa (config: units in the key names)");
  root.set_attr("config", config.dump());
  root.set_attr("seed", static_cast<std::int64_t>(config.value("seed", std::uint64_t{1})));
}

// One dataset `name` in g: get(row) for every row (the series and the crush-event table).
template <class Row, class Get>
void write_column(h5::Group& g, const char* name, const std::vector<Row>& rows, Get get) {
  std::vector<decltype(get(Row{}))> v;
  v.reserve(rows.size());
  for (const Row& r : rows) v.push_back(get(r));
  g.write(name, v);
}

void write_series(h5::Group& parent, const std::string& name, const std::vector<SeriesRow>& rows) {
  h5::Group g = parent.create_group(name);
  auto col = [&](const char* n, auto get) { write_column(g, n, rows, get); };
  if (rows.empty()) {
    g.set_attr("rows", std::int64_t{0});
    return;
  }
  g.set_attr("rows", static_cast<std::int64_t>(rows.size()));
  col("step", [](const SeriesRow& r) { return r.step; });
  col("time", [](const SeriesRow& r) { return r.time; });
  col("stage", [](const SeriesRow& r) { return r.stage; });
  col("shear_displacement", [](const SeriesRow& r) { return r.shear_displacement; });
  col("shear_stress_nominal", [](const SeriesRow& r) { return r.shear_stress_nominal; });
  col("shear_stress_corrected", [](const SeriesRow& r) { return r.shear_stress_corrected; });
  col("shear_stress_lower_box", [](const SeriesRow& r) { return r.shear_stress_lower_box; });
  col("axial_stress", [](const SeriesRow& r) { return r.axial_stress; });
  col("height", [](const SeriesRow& r) { return r.height; });
  col("height_change", [](const SeriesRow& r) { return r.height_change; });
  col("porosity", [](const SeriesRow& r) { return r.porosity; });
  col("particle_count", [](const SeriesRow& r) { return r.particle_count; });
  col("kinetic_energy", [](const SeriesRow& r) { return r.kinetic_energy; });
  col("unbalanced_force_ratio", [](const SeriesRow& r) { return r.unbalanced_force_ratio; });
  col("coordination", [](const SeriesRow& r) { return r.coordination; });
  col("inertial_number", [](const SeriesRow& r) { return r.inertial_number; });
  col("platen_contacts", [](const SeriesRow& r) { return r.platen_contacts; });
  col("outside", [](const SeriesRow& r) { return r.outside; });
  col("wall_work", [](const SeriesRow& r) { return r.wall_work; });
  col("damping_work", [](const SeriesRow& r) { return r.damping_work; });
  std::vector<std::int64_t> cr;
  for (const SeriesRow& r : rows) cr.insert(cr.end(), r.crush_events, r.crush_events + 4);
  g.write_rows("crush_events", cr, 4);
}

std::vector<SeriesRow> read_series(const h5::Group& parent, const std::string& name, std::int64_t version) {
  std::vector<SeriesRow> rows;
  const h5::Group g = parent.group(name);
  const std::size_t n = count_attr(g, "rows");
  if (n == 0) return rows;
  auto d = [&](const char* c) { return column<double>(g, c, n); };
  auto i = [&](const char* c) { return column<std::int64_t>(g, c, n); };
  // the energy columns and the lower-box stress: zero where a version-1 file lacks them
  auto d_or_zero = [&](const char* c) { return lacks_v1_item(version, g.has(c)) ? std::vector<double>(n, 0.0) : d(c); };
  const auto step = i("step"), pc = i("particle_count"), plc = i("platen_contacts"), out = i("outside");
  const auto stage = column<std::int32_t>(g, "stage", n);
  const auto t = d("time"), u = d("shear_displacement"), tn = d("shear_stress_nominal"),
             tc = d("shear_stress_corrected"), sa = d("axial_stress"), h = d("height"), dh = d("height_change"),
             po = d("porosity"), ke = d("kinetic_energy"), ufr = d("unbalanced_force_ratio"), z = d("coordination"),
             in = d("inertial_number");
  const auto cr = checked<std::int64_t>(g, "crush_events", n, 4).data;
  const auto ww = d_or_zero("wall_work"), dw = d_or_zero("damping_work"), tl = d_or_zero("shear_stress_lower_box");
  rows.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    SeriesRow& r = rows[k];
    r.step = step[k]; r.time = t[k]; r.stage = stage[k]; r.shear_displacement = u[k];
    r.shear_stress_nominal = tn[k]; r.shear_stress_corrected = tc[k]; r.shear_stress_lower_box = tl[k];
    r.axial_stress = sa[k]; r.height = h[k]; r.height_change = dh[k]; r.porosity = po[k];
    r.particle_count = pc[k]; r.kinetic_energy = ke[k]; r.unbalanced_force_ratio = ufr[k];
    r.coordination = z[k]; r.inertial_number = in[k]; r.platen_contacts = plc[k]; r.outside = out[k];
    r.wall_work = ww[k]; r.damping_work = dw[k];
    for (int c = 0; c < 4; ++c) r.crush_events[c] = cr[4 * k + c];
  }
  return rows;
}

std::string index_name(std::size_t k) {
  char buf[24];  // room for any size_t
  std::snprintf(buf, sizeof buf, "%03zu", k);
  return buf;
}

void write_snapshot_particles(h5::Group& g, const Snapshot& s) {
  g.write("id", s.id);
  g.write_rows("x", flat(s.x), 3);
  g.write("r", s.r);
  g.write("generation", s.generation);
  g.write("parent", s.parent);
}

void write_snapshots(h5::Group& root, const std::vector<Snapshot>& snaps) {
  h5::Group sg = root.create_group("snapshots");
  sg.set_attr("count", static_cast<std::int64_t>(snaps.size()));
  for (std::size_t k = 0; k < snaps.size(); ++k) {
    const Snapshot& s = snaps[k];
    h5::Group g = sg.create_group(index_name(k));
    g.set_attr("target_displacement", s.target);
    g.set_attr("step", s.step);
    g.set_attr("shear_displacement", s.displacement);
    h5::Group cg = g.create_group("contacts");
    std::vector<std::int64_t> ci, cj;
    std::vector<std::int32_t> cw;
    std::vector<double> pt, nr, fn, ft, mo, ov;
    for (const ContactRecord& c : s.contacts) {
      ci.push_back(c.id_i); cj.push_back(c.id_j); cw.push_back(c.wall);
      for (int a = 0; a < 3; ++a) {
        pt.push_back(c.point[a]); nr.push_back(c.normal[a]); ft.push_back(c.ft[a]); mo.push_back(c.moment[a]);
      }
      fn.push_back(c.fn); ov.push_back(c.overlap);
    }
    cg.write("id_i", ci); cg.write("id_j", cj); cg.write("wall", cw);
    cg.write_rows("point", pt, 3); cg.write_rows("normal", nr, 3); cg.write("fn", fn);
    cg.write_rows("ft", ft, 3); cg.write_rows("moment", mo, 3); cg.write("overlap", ov);
    h5::Group pg = g.create_group("particles");
    write_snapshot_particles(pg, s);
  }
}

std::vector<Snapshot> read_snapshots(const h5::Group& root, std::int64_t version) {
  std::vector<Snapshot> out;
  const h5::Group sg = root.group("snapshots");
  const std::size_t n = count_attr(sg, "count");
  for (std::size_t k = 0; k < n; ++k) {
    const h5::Group g = sg.group(index_name(k));
    Snapshot s;
    s.target = g.attr_double("target_displacement");
    s.step = g.attr_int64("step");
    s.displacement = g.attr_double("shear_displacement");
    const h5::Group cg = g.group("contacts");
    const auto ci = column<std::int64_t>(cg, "id_i", kAnyRows);
    const std::size_t nc = ci.size();
    const auto cj = column<std::int64_t>(cg, "id_j", nc);
    const auto cw = column<std::int32_t>(cg, "wall", nc);
    const auto pt = vectors(cg, "point", nc), nr = vectors(cg, "normal", nc), ft = vectors(cg, "ft", nc),
               mo = vectors(cg, "moment", nc);
    const auto fn = column<double>(cg, "fn", nc), ov = column<double>(cg, "overlap", nc);
    for (std::size_t c = 0; c < nc; ++c) {
      ContactRecord r;
      r.id_i = ci[c]; r.id_j = cj[c]; r.wall = cw[c]; r.point = pt[c]; r.normal = nr[c]; r.fn = fn[c];
      r.ft = ft[c]; r.moment = mo[c]; r.overlap = ov[c];
      s.contacts.push_back(r);
    }
    const h5::Group pg = g.group("particles");
    s.id = column<std::int64_t>(pg, "id", kAnyRows);
    const std::size_t np = s.id.size();
    s.x = vectors(pg, "x", np);
    s.r = column<double>(pg, "r", np);
    s.generation = column<std::int32_t>(pg, "generation", np);
    s.parent = lacks_v1_item(version, pg.has("parent")) ? std::vector<ParticleId>(np, -1)  // all originals then
                                                        : column<std::int64_t>(pg, "parent", np);
    out.push_back(std::move(s));
  }
  return out;
}

// The crush-event table (docs/shear.md): one row per crush, in the order they happened.
void write_crush_events(h5::Group& parent, const std::string& name, const std::vector<CrushEvent>& ev) {
  h5::Group g = parent.create_group(name);
  g.set_attr("rows", static_cast<std::int64_t>(ev.size()));
  auto col = [&](const char* n, auto get) { write_column(g, n, ev, get); };
  col("step", [](const CrushEvent& e) { return e.step; });
  col("shear_displacement", [](const CrushEvent& e) { return e.displacement; });
  col("parent_id", [](const CrushEvent& e) { return e.parent; });
  std::vector<std::int64_t> ch;
  std::vector<double> pos;
  for (const CrushEvent& e : ev) {
    ch.insert(ch.end(), e.children.begin(), e.children.end());
    pos.insert(pos.end(), {e.position.x(), e.position.y(), e.position.z()});
  }
  g.write_rows("child_ids", ch, 4);
  g.write_rows("position", pos, 3);
  col("diameter", [](const CrushEvent& e) { return e.diameter; });
  col("q", [](const CrushEvent& e) { return e.q; });
  col("q_lim", [](const CrushEvent& e) { return e.q_lim; });
  col("generation", [](const CrushEvent& e) { return e.generation; });
  col("kinetic_energy_parent", [](const CrushEvent& e) { return e.ke_parent; });
  col("kinetic_energy_birth", [](const CrushEvent& e) { return e.ke_birth; });
  col("growth_work", [](const CrushEvent& e) { return e.growth_work; });
  col("kinetic_energy_injected", [](const CrushEvent& e) { return e.ke_injected; });
  col("max_overlap_ratio", [](const CrushEvent& e) { return e.max_overlap_ratio; });
  col("growing", [](const CrushEvent& e) { return e.growing; });
}

std::vector<CrushEvent> read_crush_events(const h5::Group& parent, const std::string& name, std::int64_t version) {
  std::vector<CrushEvent> ev;
  if (lacks_v1_item(version, parent.has(name))) return ev;  // from an engine without crushing
  const h5::Group g = parent.group(name);
  const std::size_t n = count_attr(g, "rows");
  if (n == 0) return ev;
  auto d = [&](const char* c) { return column<double>(g, c, n); };
  auto i = [&](const char* c) { return column<std::int64_t>(g, c, n); };
  auto i32 = [&](const char* c) { return column<std::int32_t>(g, c, n); };
  const auto step = i("step"), pid = i("parent_id");
  const auto u = d("shear_displacement"), dia = d("diameter"), q = d("q"), ql = d("q_lim"), kp = d("kinetic_energy_parent"),
             kb = d("kinetic_energy_birth"), gw = d("growth_work"), ki = d("kinetic_energy_injected"),
             mo = d("max_overlap_ratio");
  const auto gen = i32("generation"), gr = i32("growing");
  const auto ch = checked<std::int64_t>(g, "child_ids", n, 4);
  const auto pos = checked<double>(g, "position", n, 3);
  ev.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    CrushEvent& e = ev[k];
    e.step = step[k]; e.displacement = u[k]; e.parent = pid[k];
    for (int c = 0; c < 4; ++c) e.children[c] = ch(k, c);
    e.position = Vec3(pos(k, 0), pos(k, 1), pos(k, 2));
    e.diameter = dia[k]; e.q = q[k]; e.q_lim = ql[k]; e.generation = gen[k]; e.ke_parent = kp[k];
    e.ke_birth = kb[k]; e.growth_work = gw[k]; e.ke_injected = ki[k]; e.max_overlap_ratio = mo[k]; e.growing = gr[k];
  }
  return ev;
}

void write_stress_history(h5::Group& parent, const StressHistory& h) {
  if (!h.active()) return;
  h5::Group g = parent.create_group("stress_history");
  g.set_attr("first_step", h.first_step);
  g.write("id", h.id);
  g.write("diameter", h.diameter);
  g.write("q_max", h.q_max);
}

void write_summary(h5::Group& root, const Apparatus& a) {
  h5::Group c = root.create_group("consolidation");
  const ConsolidationSummary& s = a.consolidation;
  c.set_attr("steps", s.steps);
  c.set_attr("time", s.time);
  c.set_attr("porosity", s.porosity);
  c.set_attr("coordination", s.coordination);
  c.set_attr("unbalanced_force_ratio", s.ufr);
  c.set_attr("axial_stress", s.sigma_axial);
  c.set_attr("height", s.height);
  c.set_attr("particles", s.particles);
  c.set_attr("target_porosity", a.cfg.porosity);
  c.set_attr("loose_height", a.loose_height());
  c.set_attr("compression_end_height", a.compression_end_height);
  if (!a.gradation.size.empty()) {
    h5::Group g = root.create_group("gradation");
    g.write("size", a.gradation.size);
    g.write("target_passing", a.gradation.target_passing);
    g.write("generated_passing", a.gradation.generated_passing);
  }
}

}  // namespace

void write_shear_state(h5::Group& root, const Apparatus& a, const json& config,
                       const std::vector<Simulation::HistoryEntry>& history) {
  write_header(root, "crushbox.shear_state", config);
  const Simulation& sim = a.sim;
  h5::Group st = root.create_group("state");
  st.set_attr("step", sim.step_count());
  st.set_attr("time", sim.time());
  st.set_attr("dt", sim.params.dt);
  st.set_attr("skin", sim.params.skin);
  st.set_attr("stage", static_cast<std::int64_t>(a.stage));
  st.set_attr("stage_name", stage_name(a.stage));
  st.set_attr("stage_start_step", a.stage_start_step);
  st.set_attr("platen_contacts", a.platen_contacts);
  st.set_attr("servo_integral_velocity", a.servo_integral_velocity);
  st.set_attr("shear_start_height", a.shear_start_height);
  st.set_attr("compression_end_height", a.compression_end_height);
  st.set_attr("shear_start_step", a.shear_start_step);
  st.set_attr("loose_height", a.loose_height());
  st.set_attr("servo_sum_dev", a.servo.sum_dev);
  st.set_attr("servo_sum_abs", a.servo.sum_abs);
  st.set_attr("servo_max_abs", a.servo.max_abs);
  st.set_attr("servo_count", a.servo.count);
  std::ostringstream rs;
  rs << a.rng;
  st.set_attr("rng_mt19937_64", rs.str());
  st.write("crush_events", std::vector<std::int64_t>(a.crush, a.crush + 4));
  st.set_attr("wall_work", a.wall_work);
  st.set_attr("damping_work", a.damping_work);
  st.set_attr("shear_start_mass", a.shear_start_mass);
  st.set_attr("shear_start_volume", a.shear_start_volume);
  st.set_attr("growth_steps", a.fragmentation.params.growth_steps);  // derived at the shear stage's dt
  write_crush_events(st, "crush_table", a.fragmentation.events);
  write_stress_history(st, a.stress_history);
  {
    h5::Group gg = st.create_group("growing");
    std::vector<std::int64_t> gid, gb, ge;
    std::vector<double> r0, r1;
    for (const GrowingChild& g : a.fragmentation.growing) {
      gid.push_back(g.id); gb.push_back(g.progress); ge.push_back(g.event); r0.push_back(g.r0); r1.push_back(g.r1);
    }
    gg.write("id", gid); gg.write("progress", gb); gg.write("event", ge); gg.write("r0", r0); gg.write("r1", r1);
  }

  const Particles& P = sim.particles;  // storage order, not id order: the order matters
  h5::Group pg = st.create_group("particles");
  pg.write("id", P.id);
  pg.write("parent", P.parent);
  pg.write("generation", P.generation);
  pg.write_rows("x", flat(P.x), 3);
  pg.write_rows("v", flat(P.v), 3);
  pg.write_rows("w", flat(P.w), 3);
  pg.write_rows("f", flat(P.f), 3);
  pg.write_rows("t", flat(P.t), 3);
  std::vector<double> s;
  for (const Sym3& x : P.stress) s.insert(s.end(), {x.xx, x.yy, x.zz, x.yz, x.xz, x.xy});
  pg.write_rows("stress", s, 6);
  pg.write("r", P.r);
  pg.write("m", P.m);
  pg.write("inv_m", P.inv_m);
  pg.write("inv_i", P.inv_i);
  pg.write("mass_scale", P.mass_scale);
  pg.write("fixed", P.fixed);

  h5::Group hg = st.create_group("history");
  std::vector<std::int64_t> ha, hb;
  std::vector<double> hf, hm;
  for (const auto& e : history) {
    ha.push_back(e.a);
    hb.push_back(e.b);
    hf.insert(hf.end(), {e.h.shear_force.x(), e.h.shear_force.y(), e.h.shear_force.z()});
    hm.insert(hm.end(), {e.h.rolling_moment.x(), e.h.rolling_moment.y(), e.h.rolling_moment.z()});
  }
  hg.write("a", ha);
  hg.write("b", hb);
  hg.write_rows("shear_force", hf, 3);
  hg.write_rows("rolling_moment", hm, 3);

  h5::Group wg = st.create_group("walls");
  std::vector<std::string> names;
  std::vector<Vec3> c, n, u, v, vel, f, m;
  std::vector<double> hu, hv, mu, mur;
  for (const Wall& w : sim.walls) {
    names.push_back(w.name); c.push_back(w.centre); n.push_back(w.normal); u.push_back(w.u); v.push_back(w.v);
    vel.push_back(w.velocity); f.push_back(w.force); m.push_back(w.moment);
    hu.push_back(w.half_u); hv.push_back(w.half_v); mu.push_back(w.friction); mur.push_back(w.rolling_friction);
  }
  wg.write_strings("name", names);
  wg.write_rows("centre", flat(c), 3);
  wg.write_rows("normal", flat(n), 3);
  wg.write_rows("u", flat(u), 3);
  wg.write_rows("v", flat(v), 3);
  wg.write("half_u", hu);
  wg.write("half_v", hv);
  wg.write_rows("velocity", flat(vel), 3);
  wg.write_rows("force", flat(f), 3);
  wg.write_rows("moment", flat(m), 3);
  wg.write("friction", mu);
  wg.write("rolling_friction", mur);

  write_summary(root, a);
  write_series(root, "prepare_series", a.prepare_series);
  write_series(root, "series", a.shear_series);
  write_snapshots(root, a.snapshots);
}

namespace {

// The file's layout version: 1 to kShearFormatVersion. A newer file may hold items this
// engine would drop or misread, so it is refused rather than read in part.
std::int64_t format_version_of(const std::string& path, const h5::Group& root) {
  if (!root.has_attr("format_version")) throw StateError(path + ": no attribute 'format_version'");
  const std::int64_t v = root.attr_int64("format_version");
  const std::string reads = "this engine reads versions 1 to " + std::to_string(kShearFormatVersion);
  if (v > kShearFormatVersion)
    throw StateError(path + ": attribute 'format_version' = " + std::to_string(v) +
                     ": written by a newer engine (" + reads + "); use that engine or a newer one");
  if (v < 1) throw StateError(path + ": attribute 'format_version' = " + std::to_string(v) + " is not a version (" +
                              reads + ")");
  return v;
}

// Runs `read(root, version)` on the open state file; any failure becomes a StateError that
// names the file (the h5 layer's messages already start with it).
template <class Read>
auto read_state_file(const std::string& path, Read read) {
  try {
    h5::File f = h5::File::open(path);
    const std::string fmt = f.root().has_attr("format") ? f.root().attr_string("format") : std::string("no format");
    if (fmt != "crushbox.shear_state")
      throw StateError(path + ": not a crushbox shear state file (format: " + fmt + ")");
    return read(f.root(), format_version_of(path, f.root()));
  } catch (const StateError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    const std::string m = e.what();
    throw StateError(m.rfind(path + ":", 0) == 0 ? m : path + ": " + m);
  }
}

json config_of(const std::string& path, const h5::Group& root) {
  json cfg;
  try {
    cfg = json::parse(root.attr_string("config"));
  } catch (const json::exception& e) {
    throw StateError(path + ": attribute 'config': not valid JSON (" + e.what() + ")");
  }
  if (!cfg.is_object()) throw StateError(path + ": attribute 'config': not a JSON object");
  return cfg;
}

Stage stage_of(const std::string& path, const h5::Group& st) {
  const std::int64_t k = st.attr_int64("stage");
  if (k < static_cast<std::int64_t>(Stage::compress) || k > static_cast<std::int64_t>(Stage::done))
    throw StateError(path + ": /state: attribute 'stage' = " + std::to_string(k) + " is not a stage");
  return static_cast<Stage>(k);
}

void read_state(const std::string& path, const h5::Group& root, std::int64_t version, Apparatus& a) {
  const h5::Group st = root.group("state");
  Simulation& sim = a.sim;
  auto bad = [&](const std::string& where, const std::string& what) { throw StateError(path + ": " + where + ": " + what); };

  // walls exactly as saved (geometry, velocity and the loads of the last step)
  a.build_walls(st.attr_double("loose_height"));
  const h5::Group wg = st.group("walls");
  const std::size_t nw = sim.walls.size();
  const auto c = vectors(wg, "centre", kAnyRows);
  if (c.size() != nw)
    bad("/state/walls/centre", std::to_string(c.size()) + " walls, the apparatus has " + std::to_string(nw));
  const auto n = vectors(wg, "normal", nw), u = vectors(wg, "u", nw), v = vectors(wg, "v", nw),
             vel = vectors(wg, "velocity", nw), fo = vectors(wg, "force", nw), mo = vectors(wg, "moment", nw);
  const auto hu = column<double>(wg, "half_u", nw), hv = column<double>(wg, "half_v", nw);
  const auto mu = column<double>(wg, "friction", nw), mur = column<double>(wg, "rolling_friction", nw);
  for (std::size_t k = 0; k < nw; ++k) {
    Wall& w = sim.walls[k];
    w.centre = c[k]; w.normal = n[k]; w.u = u[k]; w.v = v[k]; w.velocity = vel[k]; w.force = fo[k]; w.moment = mo[k];
    w.half_u = hu[k]; w.half_v = hv[k]; w.friction = mu[k]; w.rolling_friction = mur[k];
  }

  // particles in their storage order, every field as saved
  const h5::Group pg = st.group("particles");
  const auto id = column<std::int64_t>(pg, "id", kAnyRows);
  const std::size_t np = id.size();
  const auto parent = column<std::int64_t>(pg, "parent", np);
  const auto gen = column<std::int32_t>(pg, "generation", np);
  const auto x = vectors(pg, "x", np), vv = vectors(pg, "v", np), w = vectors(pg, "w", np), pf = vectors(pg, "f", np),
             pt = vectors(pg, "t", np);
  const auto s = checked<double>(pg, "stress", np, 6);
  const auto r = column<double>(pg, "r", np), m = column<double>(pg, "m", np), im = column<double>(pg, "inv_m", np),
             ii = column<double>(pg, "inv_i", np), ms = column<double>(pg, "mass_scale", np);
  const auto fx = column<std::uint8_t>(pg, "fixed", np);
  sim.particles = Particles{};
  Particles& P = sim.particles;
  for (std::size_t k = 0; k < np; ++k) {
    // Ids index a table of slots: every crush adds 4 ids and 3 particles, so the ids of any
    // state the engine writes lie below 4 × the particle count.
    if (id[k] < 0 || static_cast<std::size_t>(id[k]) >= 4 * np)
      bad("/state/particles/id", "row " + std::to_string(k) + ": id " + std::to_string(id[k]) + " is outside [0, " +
                                     std::to_string(4 * np) + ")");
    if (!(r[k] > 0.0) || !std::isfinite(r[k]))
      bad("/state/particles/r", "row " + std::to_string(k) + ": radius " + std::to_string(r[k]) + " must be > 0 [m]");
    ParticleInit pi;
    pi.position = x[k]; pi.velocity = vv[k]; pi.spin = w[k]; pi.radius = r[k]; pi.density = a.cfg.density;
    pi.fixed = fx[k] != 0; pi.parent = parent[k]; pi.generation = gen[k]; pi.mass_scale = ms[k];
    try {
      P.add_with_id(id[k], pi);
    } catch (const std::invalid_argument& e) {
      bad("/state/particles", "row " + std::to_string(k) + ": " + e.what());
    }
    P.v[k] = vv[k]; P.w[k] = w[k]; P.f[k] = pf[k]; P.t[k] = pt[k];
    P.stress[k] = Sym3{s(k, 0), s(k, 1), s(k, 2), s(k, 3), s(k, 4), s(k, 5)};
    P.m[k] = m[k]; P.inv_m[k] = im[k]; P.inv_i[k] = ii[k];
  }

  // parameters, clock, history (forces the rebuild the saved run also did)
  a.set_params(st.attr_double("dt"), st.attr_double("skin"));
  sim.set_clock(st.attr_int64("step"), st.attr_double("time"));
  const h5::Group hg = st.group("history");
  const auto ha = column<std::int64_t>(hg, "a", kAnyRows);
  const std::size_t nh = ha.size();
  const auto hb = column<std::int64_t>(hg, "b", nh);
  const auto hf = vectors(hg, "shear_force", nh), hm = vectors(hg, "rolling_moment", nh);
  std::vector<Simulation::HistoryEntry> hist(nh);
  for (std::size_t k = 0; k < nh; ++k) {
    hist[k].a = ha[k];
    hist[k].b = hb[k];
    hist[k].h.shear_force = Lane3(hf[k].x(), hf[k].y(), hf[k].z());
    hist[k].h.rolling_moment = Lane3(hm[k].x(), hm[k].y(), hm[k].z());
  }
  sim.set_history(std::move(hist));

  a.stage = stage_of(path, st);
  a.apply_stage_params();
  a.stage_start_step = st.attr_int64("stage_start_step");
  a.platen_contacts = st.attr_int64("platen_contacts");
  a.servo_integral_velocity = st.attr_double("servo_integral_velocity");
  a.shear_start_height = st.attr_double("shear_start_height");
  // a version-1 file may come from an engine that always ended compression at H
  a.compression_end_height = lacks_v1_item(version, st.has_attr("compression_end_height"))
                                 ? a.cfg.box_height
                                 : st.attr_double("compression_end_height");
  a.shear_start_step = st.attr_int64("shear_start_step");
  a.servo.sum_dev = st.attr_double("servo_sum_dev");
  a.servo.sum_abs = st.attr_double("servo_sum_abs");
  a.servo.max_abs = st.attr_double("servo_max_abs");
  a.servo.count = st.attr_int64("servo_count");
  std::istringstream rs(st.attr_string("rng_mt19937_64"));
  rs >> a.rng;
  if (rs.fail()) bad("/state", "attribute 'rng_mt19937_64' is not a generator state");
  const auto cr = column<std::int64_t>(st, "crush_events", 4);
  for (int k = 0; k < 4; ++k) a.crush[k] = cr[k];
  // zero where a version-1 file, from an engine without these balances, lacks them
  auto balance = [&](const char* name) {
    return lacks_v1_item(version, st.has_attr(name)) ? 0.0 : st.attr_double(name);
  };
  a.wall_work = balance("wall_work");
  a.damping_work = balance("damping_work");
  a.shear_start_mass = balance("shear_start_mass");
  a.shear_start_volume = balance("shear_start_volume");
  a.fragmentation = Fragmentation{};
  a.fragmentation.params = a.cfg.crushing;
  // The saved count (derived when the shear began) keeps a resume byte-identical; a
  // version-1 file without it gets the count derived anew.
  a.fragmentation.params.growth_steps = lacks_v1_item(version, st.has_attr("growth_steps"))
                                            ? growth_steps_for(a.cfg.growth_time, sim.params.dt)
                                            : st.attr_int64("growth_steps");
  a.fragmentation.events = read_crush_events(st, "crush_table", version);
  if (!lacks_v1_item(version, st.has("growing"))) {
    const h5::Group gg = st.group("growing");
    const auto gid = column<std::int64_t>(gg, "id", kAnyRows);
    const std::size_t ng = gid.size();
    const auto gb = column<std::int64_t>(gg, "progress", ng), ge = column<std::int64_t>(gg, "event", ng);
    const auto r0 = column<double>(gg, "r0", ng), r1 = column<double>(gg, "r1", ng);
    for (std::size_t k = 0; k < ng; ++k) {
      if (P.index_of(gid[k]) < 0) bad("/state/growing/id", "row " + std::to_string(k) + ": no particle " +
                                                               std::to_string(gid[k]));
      a.fragmentation.growing.push_back({gid[k], gb[k], r0[k], r1[k], ge[k]});
    }
  }
  if (a.stage == Stage::shear && !a.cfg.unbreakable) a.fragmentation.init(sim.particles);
  a.stress_history = StressHistory{};
  // Recorded from the start of shear on, so only a state of the shear stage holds one.
  if (a.stage == Stage::shear && lacks_v1_item(version, st.has("stress_history"))) {
    // a version-1 checkpoint of an engine without stress histories: the record starts here,
    // and its first_step says so
    a.stress_history.begin(P, sim.step_count());
  } else if (a.stage == Stage::shear || st.has("stress_history")) {
    const h5::Group hg = st.group("stress_history");
    auto ids = column<std::int64_t>(hg, "id", kAnyRows);
    const std::size_t nr = ids.size();
    a.stress_history.restore(std::move(ids), column<double>(hg, "diameter", nr), column<double>(hg, "q_max", nr),
                             hg.attr_int64("first_step"));
  }

  const h5::Group cg = root.group("consolidation");
  ConsolidationSummary& cs = a.consolidation;
  cs.steps = cg.attr_int64("steps"); cs.time = cg.attr_double("time"); cs.porosity = cg.attr_double("porosity");
  cs.coordination = cg.attr_double("coordination"); cs.ufr = cg.attr_double("unbalanced_force_ratio");
  cs.sigma_axial = cg.attr_double("axial_stress"); cs.height = cg.attr_double("height");
  cs.particles = cg.attr_int64("particles");
  a.gradation = {};
  if (root.has("gradation")) {
    const h5::Group g = root.group("gradation");
    a.gradation.size = column<double>(g, "size", kAnyRows);
    a.gradation.target_passing = column<double>(g, "target_passing", a.gradation.size.size());
    a.gradation.generated_passing = column<double>(g, "generated_passing", a.gradation.size.size());
  }
  a.prepare_series = read_series(root, "prepare_series", version);
  a.shear_series = read_series(root, "series", version);
  a.snapshots = read_snapshots(root, version);
}

}  // namespace

json read_state_config(const std::string& path) {
  return read_state_file(path, [&](const h5::Group& root, std::int64_t) { return config_of(path, root); });
}

Stage read_state_stage(const std::string& path) {
  return read_state_file(path,
                         [&](const h5::Group& root, std::int64_t) { return stage_of(path, root.group("state")); });
}

void read_shear_state(const std::string& path, Apparatus& a) {
  read_state_file(path, [&](const h5::Group& root, std::int64_t version) {
    read_state(path, root, version, a);
    return 0;
  });
}

void write_shear_result(h5::Group& root, const Apparatus& a, const json& config) {
  write_header(root, "crushbox.shear_result", config);
  root.set_attr("dt", a.sim.params.dt);
  root.set_attr("prepared_stiffness_scale",
                a.prepared_stiffness_scale > 0 ? a.prepared_stiffness_scale : a.cfg.stiffness_scale);
  root.set_attr("box_width", a.cfg.box_width);
  root.set_attr("box_height", a.cfg.box_height);
  write_summary(root, a);
  h5::Group sv = root.create_group("servo");
  sv.set_attr("target_axial_stress", a.cfg.axial_stress);
  sv.set_attr("mean_deviation", a.servo.mean_dev());
  sv.set_attr("mean_abs_deviation", a.servo.mean_abs());
  sv.set_attr("max_abs_deviation", a.servo.max_abs);
  sv.set_attr("steps", a.servo.count);
  write_series(root, "prepare_series", a.prepare_series);
  write_series(root, "series", a.shear_series);
  write_snapshots(root, a.snapshots);
  write_crush_events(root, "crush_events", a.fragmentation.events);
  write_stress_history(root, a.stress_history);
  {
    // Balances and the energy bookkeeping of crushing (docs/shear.md), computed by the apparatus.
    const Balances b = a.balances();
    h5::Group cg = root.create_group("crushing");
    cg.set_attr("unbreakable", std::int64_t{a.cfg.unbreakable ? 1 : 0});
    cg.set_attr("events", b.events);
    cg.set_attr("mass_initial", b.mass_initial);
    cg.set_attr("mass_final", b.mass_final);
    cg.set_attr("volume_initial", b.volume_initial);
    cg.set_attr("volume_final", b.volume_final);
    cg.set_attr("growing_children", b.growing_children);
    cg.set_attr("missing_volume", b.missing_volume);
    cg.set_attr("wall_work", b.wall_work);
    cg.set_attr("damping_work", b.damping_work);
    cg.set_attr("growth_work_total", b.growth_work_total);
    cg.set_attr("kinetic_energy_injected_total", b.kinetic_energy_injected_total);
    cg.set_attr("kinetic_energy_injected_max", b.kinetic_energy_injected_max);
    cg.set_attr("kinetic_energy_change_at_birth_total", b.kinetic_energy_change_at_birth_total);
    cg.set_attr("max_overlap_ratio", b.max_overlap_ratio);
    cg.set_attr("smallest_diameter", b.smallest_diameter);
    cg.set_attr("smallest_inertial_number", b.smallest_inertial_number);
  }
  h5::Group fg = root.create_group("final");
  fg.set_attr("step", a.sim.step_count());
  fg.set_attr("shear_displacement", a.displacement());
  h5::Group pg = fg.create_group("particles");
  write_snapshot_particles(pg, a.particle_snapshot());
}

void write_provenance(h5::Group& root, const ShearProvenance& p, const std::string& end_utc) {
  if (!p.enabled) return;
  h5::Group g = root.create_group("provenance");
  g.set_attr("command_line", p.command_line);
  g.set_attr("start_utc", p.start_utc);
  g.set_attr("end_utc", end_utc);
  g.set_attr("threads", std::int64_t{p.threads});
  g.set_attr("crushbox_version", CRUSHBOX_VERSION);
  g.set_attr("crushbox_git_commit", git_commit());
  if (root.has_attr("config")) g.set_attr("config", root.attr_string("config"));
  if (root.has_attr("seed")) g.set_attr("seed", root.attr_int64("seed"));
}

}  // namespace crushbox
