#include "crushbox/io/scene.hpp"
#include "crushbox/io/build_info.hpp"
#include "crushbox/io/yaml_checked.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "crushbox/io/hdf5.hpp"

namespace crushbox {

namespace {

using json = nlohmann::ordered_json;
constexpr double kInf = std::numeric_limits<double>::infinity();

// ------------------------------------------------------------------ YAML access with checks

using namespace yaml_checked;

int as_axis(const Ctx& c, const Value& v) {
  if (v.node.IsScalar()) {
    const std::string& s = v.node.Scalar();
    if (s == "x" || s == "0") return 0;
    if (s == "y" || s == "1") return 1;
    if (s == "z" || s == "2") return 2;
  }
  c.fail(v.mark, v.path, "expected an axis x, y or z, got " + describe(v.node));
}

json j3(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
// Unbounded extents are null in the resolved scene (JSON has no infinity).
json jext(double x) { return std::isinf(x) ? json(nullptr) : json(x); }

const char* axis_name(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

// ------------------------------------------------------------------ sections

ContactParams parse_contact(const Ctx& c, const MapView& top, json& out) {
  ContactParams p;
  if (const Value* v = top.find("contact")) {
    MapView m(c, *v, {"kn", "ks", "mu", "mu_roll", "beta_n", "beta_s", "rolling"});
    p.kn = m.number("kn", p.kn);
    check(c, m, "kn", p.kn > 0.0, "must be > 0 [N/m]");
    p.ks = m.number("ks", p.ks);
    check(c, m, "ks", p.ks >= 0.0, "must be >= 0 [N/m]");
    p.mu = m.number("mu", p.mu);
    check(c, m, "mu", p.mu >= 0.0, "must be >= 0");
    p.mu_roll = m.number("mu_roll", p.mu_roll);
    check(c, m, "mu_roll", p.mu_roll >= 0.0, "must be >= 0");
    p.beta_n = m.number("beta_n", p.beta_n);
    check(c, m, "beta_n", p.beta_n >= 0.0 && p.beta_n < 1.0, "must be in [0, 1)");
    p.beta_s = m.number("beta_s", p.beta_s);
    check(c, m, "beta_s", p.beta_s >= 0.0 && p.beta_s < 1.0, "must be in [0, 1)");
    p.rolling = m.boolean("rolling", p.rolling);
  }
  out = {{"kn", p.kn},         {"ks", p.ks},         {"mu", p.mu},          {"mu_roll", p.mu_roll},
         {"beta_n", p.beta_n}, {"beta_s", p.beta_s}, {"rolling", p.rolling}};
  return p;
}

void parse_particles(const Ctx& c, const MapView& top, Simulation& sim, json& out) {
  const Value& list = top.require("particles");
  if (!list.node.IsSequence()) c.fail(list.mark, list.path, "expected a list of particles, got " + describe(list.node));
  if (list.node.size() == 0) c.fail(list.mark, list.path, "must hold at least one particle");
  out = json::array();
  for (std::size_t k = 0; k < list.node.size(); ++k) {
    MapView m(c, element(list, k), {"position", "velocity", "spin", "radius", "density", "fixed"});
    ParticleInit p;
    p.position = as_vec3(c, m.require("position"));
    p.velocity = m.vec3("velocity", Vec3::Zero());
    p.spin = m.vec3("spin", Vec3::Zero());
    p.radius = as_number(c, m.require("radius"));
    check(c, m, "radius", p.radius > 0.0, "must be > 0 [m]");
    p.density = m.number("density", p.density);
    check(c, m, "density", p.density > 0.0, "must be > 0 [kg/m^3]");
    p.fixed = m.boolean("fixed", false);
    sim.particles.add(p);
    out.push_back({{"position", j3(p.position)},
                   {"velocity", j3(p.velocity)},
                   {"spin", j3(p.spin)},
                   {"radius", p.radius},
                   {"density", p.density},
                   {"fixed", p.fixed}});
  }
}

void parse_walls(const Ctx& c, const MapView& top, Simulation& sim, json& out) {
  out = json::array();
  if (const Value* list = top.find("walls")) {
    if (!list->node.IsSequence() && !list->node.IsNull())
      c.fail(list->mark, list->path, "expected a list of walls, got " + describe(list->node));
    for (std::size_t k = 0; list->node.IsSequence() && k < list->node.size(); ++k) {
      MapView m(c, element(*list, k),
                {"name", "centre", "normal", "u", "half_u", "half_v", "velocity", "friction", "rolling_friction"});
      const std::string name = m.has("name") ? as_string(c, m.require("name")) : "wall" + std::to_string(k);
      check(c, m, "name", !name.empty(), "must not be empty");
      for (const Wall& w : sim.walls) check(c, m, "name", w.name != name, "duplicate wall name '" + name + "'");
      const Vec3 centre = as_vec3(c, m.require("centre"));
      const Vec3 normal = as_vec3(c, m.require("normal"));
      check(c, m, "normal", normal.norm() > 0.0, "must be a non-zero vector");
      Vec3 hint = Vec3::UnitX();
      if (m.has("u")) {
        hint = as_vec3(c, m.require("u"));
        const Vec3 n = normal.normalized();
        check(c, m, "u", (hint - hint.dot(n) * n).norm() > 1e-9 * hint.norm(),
              "must be a non-zero vector not parallel to the normal");
      }
      // Null stands for unbounded, so the resolved scene (which writes null) parses back.
      auto extent = [&](const char* key) {
        const Value* v = m.find(key);
        if (!v || v->node.IsNull()) return kInf;
        const double x = as_number(c, *v, true);
        check(c, m, key, x > 0.0, "must be > 0 [m] (or .inf)");
        return x;
      };
      const double hu = extent("half_u"), hv = extent("half_v");
      Wall w = make_wall(name, centre, normal, hint, hu, hv);
      w.velocity = m.vec3("velocity", Vec3::Zero());
      w.friction = m.number("friction", 0.0);
      check(c, m, "friction", w.friction >= 0.0, "must be >= 0");
      w.rolling_friction = m.number("rolling_friction", 0.0);
      check(c, m, "rolling_friction", w.rolling_friction >= 0.0, "must be >= 0");
      out.push_back({{"name", w.name},
                     {"centre", j3(w.centre)},
                     {"normal", j3(w.normal)},
                     {"u", j3(w.u)},
                     {"half_u", jext(w.half_u)},
                     {"half_v", jext(w.half_v)},
                     {"velocity", j3(w.velocity)},
                     {"friction", w.friction},
                     {"rolling_friction", w.rolling_friction}});
      sim.walls.push_back(std::move(w));
    }
  }
}

// The periodic box; its size is checked against the interaction range later (needs skin).
// `out` stays null without one.
void parse_periodic(const Ctx& c, const MapView& top, Simulation& sim, json& out) {
  const Value* v = top.find("periodic");
  if (!v) return;
  MapView m(c, *v, {"axes", "lo", "hi", "pure_shear"});
  Domain& d = sim.domain;
  const Value& axes = m.require("axes");
  if (!axes.node.IsSequence()) c.fail(axes.mark, axes.path, "expected a list, e.g. [x, y] or [true, true, false]");
  // Either axis names ([x, z]) or three flags ([true, false, true]).
  bool names = axes.node.size() > 0;
  for (std::size_t k = 0; k < axes.node.size(); ++k) {
    const YAML::Node a = axes.node[k];
    names = names && a.IsScalar() && (a.Scalar() == "x" || a.Scalar() == "y" || a.Scalar() == "z");
  }
  if (names) {
    for (std::size_t k = 0; k < axes.node.size(); ++k) {
      const Value e = element(axes, k);
      const int a = as_axis(c, e);
      if (d.periodic[a]) c.fail(e.mark, e.path, std::string("axis ") + axis_name(a) + " given twice");
      d.periodic[a] = true;
    }
  } else {
    if (axes.node.size() != 3)
      c.fail(axes.mark, axes.path, "expected axis names like [x, y] or three flags like [true, true, false]");
    for (std::size_t k = 0; k < 3; ++k) d.periodic[k] = as_bool(c, element(axes, k));
  }
  if (!d.any_periodic()) c.fail(axes.mark, axes.path, "no axis is periodic (leave 'periodic' out instead)");
  d.lo0 = as_vec3(c, m.require("lo"));
  d.hi0 = as_vec3(c, m.require("hi"));
  for (int a = 0; a < 3; ++a)
    if (d.periodic[a] && !(d.hi0[a] > d.lo0[a]))
      c.fail(m.require("hi").mark, m.path("hi"),
             std::string("must exceed lo on the periodic axis ") + axis_name(a));
  json axes_out = json::array();
  for (int a = 0; a < 3; ++a)
    if (d.periodic[a]) axes_out.push_back(axis_name(a));
  out = {{"axes", axes_out}, {"lo", j3(d.lo0)}, {"hi", j3(d.hi0)}};
  if (const Value* ps = m.find("pure_shear")) {
    MapView s(c, *ps, {"rate", "compress_axis", "extend_axis"});
    d.shear.on = true;
    d.shear.rate = as_number(c, s.require("rate"));
    const Value& ca = s.require("compress_axis");
    const Value& ea = s.require("extend_axis");
    d.shear.compress_axis = as_axis(c, ca);
    d.shear.extend_axis = as_axis(c, ea);
    if (!d.periodic[d.shear.compress_axis]) c.fail(ca.mark, ca.path, "must be a periodic axis");
    if (!d.periodic[d.shear.extend_axis]) c.fail(ea.mark, ea.path, "must be a periodic axis");
    if (d.shear.compress_axis == d.shear.extend_axis) c.fail(ea.mark, ea.path, "must differ from compress_axis");
    out["pure_shear"] = {{"rate", d.shear.rate},
                         {"compress_axis", axis_name(d.shear.compress_axis)},
                         {"extend_axis", axis_name(d.shear.extend_axis)}};
  }
}

// The neighbour grid needs every periodic length >= twice the interaction range, at the
// start and at the end of the run (the box deforms monotonically under pure shear).
void check_periodic_size(const Ctx& c, const MapView& top, const Simulation& sim, double t_end) {
  const Domain& d = sim.domain;
  if (!d.any_periodic()) return;
  const Value& pv = *top.find("periodic");
  if (d.shear.on && !(1.0 - d.shear.rate * t_end > 0.0))
    c.fail(pv.mark, pv.path + ".pure_shear.rate",
           "the compressed axis would shrink to zero within the run (rate·steps·dt >= 1)");
  double rmax = 0.0;
  for (double r : sim.particles.r) rmax = std::max(rmax, r);
  const double range = 2.0 * rmax + sim.params.skin;
  for (double t : {0.0, t_end}) {
    const Vec3 len = d.length(t);
    for (int a = 0; a < 3; ++a)
      if (d.periodic[a] && len[a] < 2.0 * range) {
        std::ostringstream msg;
        msg << "periodic length along " << axis_name(a) << " is " << len[a] << " m"
            << (t > 0.0 ? " at the end of the run" : "") << ", less than twice the interaction range 2·(2·r_max + skin) = "
            << 2.0 * range << " m";
        c.fail(pv.mark, pv.path, msg.str());
      }
  }
}

Scene build_scene(const YAML::Node& root, const Ctx& c) {
  const Value top_v{root, root.Mark(), ""};
  if (!root.IsDefined() || root.IsNull())
    c.fail(root.Mark(), "", "the scene is empty (needs at least particles, steps, output_every)");
  const MapView top(c, top_v,
                    {"description", "particles", "walls", "contact", "local_damping", "gravity", "periodic", "dt",
                     "dt_safety", "skin", "steps", "output_every"});
  Scene s;
  Simulation& sim = s.sim;
  if (top.has("description")) s.description = as_string(c, top.require("description"));
  s.steps = as_integer(c, top.require("steps"));
  check(c, top, "steps", s.steps >= 0, "must be >= 0");
  s.output_every = as_integer(c, top.require("output_every"));
  check(c, top, "output_every", s.output_every >= 1, "must be >= 1");

  json contact, particles, walls, periodic;
  sim.params.contact = parse_contact(c, top, contact);
  sim.params.local_damping = top.number("local_damping", 0.0);
  check(c, top, "local_damping", sim.params.local_damping >= 0.0 && sim.params.local_damping < 1.0,
        "must be in [0, 1)");
  sim.params.gravity = top.vec3("gravity", Vec3::Zero());
  parse_particles(c, top, sim, particles);
  parse_walls(c, top, sim, walls);
  parse_periodic(c, top, sim, periodic);

  if (top.has("dt") && top.has("dt_safety"))
    c.fail(top.require("dt_safety").mark, "dt_safety", "give either dt or dt_safety, not both");
  if (top.has("dt")) {
    sim.params.dt = top.number("dt", 0.0);
    check(c, top, "dt", sim.params.dt > 0.0, "must be > 0 [s]");
  } else {
    const double safety = top.number("dt_safety", 0.2);
    check(c, top, "dt_safety", safety > 0.0 && safety <= 1.0, "must be in (0, 1]");
    bool any_free = false;
    for (std::size_t k = 0; k < sim.particles.size(); ++k) any_free = any_free || !sim.particles.fixed[k];
    if (!any_free)
      c.fail(top.require("particles").mark, "particles",
             "every particle is fixed, so dt_safety cannot set the time step: give dt");
    sim.params.dt = sim.stable_time_step(safety);
  }
  sim.params.skin = top.number("skin", 0.0);
  check(c, top, "skin", sim.params.skin >= 0.0, "must be >= 0 [m] (0 = automatic)");

  try {
    sim.init();  // resolves the automatic skin
  } catch (const std::exception& e) {
    c.fail(top_v.mark, "", e.what());
  }
  check_periodic_size(c, top, sim, static_cast<double>(s.steps) * sim.params.dt);

  // The resolved scene, in the order of docs/scene.md.
  json& out = s.resolved;
  if (top.has("description")) out["description"] = s.description;
  out["steps"] = s.steps;
  out["output_every"] = s.output_every;
  out["dt"] = sim.params.dt;
  out["skin"] = sim.params.skin;
  out["gravity"] = j3(sim.params.gravity);
  out["local_damping"] = sim.params.local_damping;
  out["contact"] = std::move(contact);
  if (!periodic.is_null()) out["periodic"] = std::move(periodic);
  out["walls"] = std::move(walls);
  out["particles"] = std::move(particles);
  return s;
}

std::string frame_name(std::int64_t index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06lld", static_cast<long long>(index));
  return buf;
}

}  // namespace

// ------------------------------------------------------------------ parsing entry points

Scene parse_scene(const std::string& text, const std::string& name) {
  const Ctx c(name, [](const std::string& m) { throw SceneError(m); });
  const YAML::Node root = load_one_document(c, text);
  try {
    return build_scene(root, c);
  } catch (const SceneError&) {
    throw;
  } catch (const YAML::Exception& e) {  // a node access we did not foresee
    c.fail(e.mark, "", e.msg);
  }
}

Scene load_scene(const std::string& path) {
  return parse_scene(read_input_file(path, "scene file", [](const std::string& m) { throw SceneError(m); }), path);
}

std::vector<std::int64_t> output_steps(std::int64_t steps, std::int64_t output_every) {
  std::vector<std::int64_t> out;
  for (std::int64_t k = 0; k <= steps; k += output_every) out.push_back(k);
  if (out.back() != steps) out.push_back(steps);
  return out;
}

// ------------------------------------------------------------------ output

void write_scene_header(h5::Group& root, const Scene& scene) {
  root.set_attr("format", "crushbox.scene");
  root.set_attr("format_version", 1);
  root.set_attr("crushbox_version", CRUSHBOX_VERSION);
  root.set_attr("crushbox_git_commit", git_commit());
  root.set_attr("units", "SI: m, kg, s, N, N*m, Pa");
  root.set_attr("scene", scene.resolved.dump());

  const auto when = output_steps(scene.steps, scene.output_every);
  std::vector<double> times;
  for (std::int64_t k : when) times.push_back(static_cast<double>(k) * scene.sim.params.dt);
  root.write("frame_step", when);
  root.write("frame_time", times);

  const auto& W = scene.sim.walls;
  h5::Group g = root.create_group("walls");
  std::vector<std::string> names;
  std::vector<double> normal, u, v, vel, hu, hv, mu, mur;
  for (const Wall& w : W) {
    names.push_back(w.name);
    for (int a = 0; a < 3; ++a) {
      normal.push_back(w.normal[a]);
      u.push_back(w.u[a]);
      v.push_back(w.v[a]);
      vel.push_back(w.velocity[a]);
    }
    hu.push_back(w.half_u);
    hv.push_back(w.half_v);
    mu.push_back(w.friction);
    mur.push_back(w.rolling_friction);
  }
  g.write_strings("name", names);
  g.write_rows("normal", normal, 3);
  g.write_rows("u", u, 3);
  g.write_rows("v", v, 3);
  g.write("half_u", hu);
  g.write("half_v", hv);
  g.write_rows("velocity", vel, 3);
  g.write("friction", mu);
  g.write("rolling_friction", mur);
}

void write_scene_provenance(h5::Group& root, int threads) {
  h5::Group p = root.create_group("provenance");
  p.set_attr("created_utc", utc_now());
  p.set_attr("threads", std::int64_t{threads});
}

void write_frame(h5::Group& frames, std::int64_t index, const Simulation& sim) {
  h5::Group g = frames.create_group(frame_name(index));
  g.set_attr("step", sim.step_count());
  g.set_attr("time", sim.time());
  g.set_attr("kinetic_energy", sim.kinetic_energy());

  // Particles in id order, so that frames compare row by row whatever the internal order.
  const Particles& P = sim.particles;
  const std::size_t n = P.size();
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return P.id[a] < P.id[b]; });
  // No force pass before the first step: no coordination, no contacts (see docs/hdf5.md).
  const bool forces = sim.step_count() > 0;
  const std::vector<std::uint16_t> z = forces ? sim.coordination() : std::vector<std::uint16_t>{};
  std::vector<std::int64_t> id, parent;
  std::vector<std::int32_t> gen, coord;
  std::vector<std::uint8_t> fixed;
  std::vector<double> x, v, w, f, t, stress, r, m, ms;
  for (std::size_t k : order) {
    id.push_back(P.id[k]);
    parent.push_back(P.parent[k]);
    gen.push_back(P.generation[k]);
    coord.push_back(k < z.size() ? z[k] : 0);
    fixed.push_back(P.fixed[k]);
    for (int a = 0; a < 3; ++a) {
      x.push_back(P.x[k][a]);
      v.push_back(P.v[k][a]);
      w.push_back(P.w[k][a]);
      f.push_back(P.f[k][a]);
      t.push_back(P.t[k][a]);
    }
    const Sym3& s = P.stress[k];
    stress.insert(stress.end(), {s.xx, s.yy, s.zz, s.yz, s.xz, s.xy});
    r.push_back(P.r[k]);
    m.push_back(P.m[k]);
    ms.push_back(P.mass_scale[k]);
  }
  h5::Group pg = g.create_group("particles");
  pg.write("id", id);
  pg.write("parent", parent);
  pg.write("generation", gen);
  pg.write_rows("x", x, 3);
  pg.write_rows("v", v, 3);
  pg.write_rows("w", w, 3);
  pg.write_rows("f", f, 3);
  pg.write_rows("t", t, 3);
  pg.write_rows("stress", stress, 6);
  pg.write("r", r);
  pg.write("m", m);
  pg.write("mass_scale", ms);
  pg.write("fixed", fixed);
  pg.write("coordination", coord);

  // Contacts in the engine's canonical order (ids; see Simulation::contacts()).
  std::vector<ContactRecord> cs;
  if (forces) cs = sim.contacts();
  std::vector<std::int64_t> ci, cj;
  std::vector<std::int32_t> cw;
  std::vector<double> point, normal, fn, ft, mom, ov;
  for (const ContactRecord& cr : cs) {
    ci.push_back(cr.id_i);
    cj.push_back(cr.id_j);
    cw.push_back(cr.wall);
    for (int a = 0; a < 3; ++a) {
      point.push_back(cr.point[a]);
      normal.push_back(cr.normal[a]);
      ft.push_back(cr.ft[a]);
      mom.push_back(cr.moment[a]);
    }
    fn.push_back(cr.fn);
    ov.push_back(cr.overlap);
  }
  h5::Group cg = g.create_group("contacts");
  cg.write("id_i", ci);
  cg.write("id_j", cj);
  cg.write("wall", cw);
  cg.write_rows("point", point, 3);
  cg.write_rows("normal", normal, 3);
  cg.write("fn", fn);
  cg.write_rows("ft", ft, 3);
  cg.write_rows("moment", mom, 3);
  cg.write("overlap", ov);

  std::vector<double> wc, wf, wm;
  for (const Wall& wl : sim.walls)
    for (int a = 0; a < 3; ++a) {
      wc.push_back(wl.centre[a]);
      wf.push_back(wl.force[a]);
      wm.push_back(wl.moment[a]);
    }
  h5::Group wg = g.create_group("walls");
  wg.write_rows("centre", wc, 3);
  wg.write_rows("force", wf, 3);
  wg.write_rows("moment", wm, 3);
}

}  // namespace crushbox
