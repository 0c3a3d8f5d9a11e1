// Finite planar walls: a rectangle with centre c, unit normal, in-plane unit axes u and
// v (u × v = normal) and half extents. A wall moves with a prescribed velocity; the
// force and moment that particles exert on it are accumulated every step.
#pragma once
#include <limits>
#include <string>

#include "crushbox/types.hpp"

namespace crushbox {

struct Wall {
  std::string name;
  Vec3 centre = Vec3::Zero();  // [m]
  Vec3 normal = Vec3::UnitZ();
  Vec3 u = Vec3::UnitX(), v = Vec3::UnitY();
  double half_u = std::numeric_limits<double>::infinity();  // [m]
  double half_v = std::numeric_limits<double>::infinity();  // [m]
  Vec3 velocity = Vec3::Zero();  // [m/s]
  double friction = 0.0;         // sliding friction μ against particles [-]
  double rolling_friction = 0.0; // μr against particles [-]
  // Accumulated over the last step: what particles exert on the wall.
  Vec3 force = Vec3::Zero();   // [N]
  Vec3 moment = Vec3::Zero();  // about the centre [N·m]
  std::int64_t contacts = 0;   // particles touching it

  // Closest point of the rectangle to p.
  Vec3 closest_point(const Vec3& p) const {
    const Vec3 d = p - centre;
    double a = d.dot(u), b = d.dot(v);
    if (a > half_u) a = half_u; else if (a < -half_u) a = -half_u;
    if (b > half_v) b = half_v; else if (b < -half_v) b = -half_v;
    return centre + a * u + b * v;
  }
};

// Builds a wall from centre and normal, choosing in-plane axes; the half extents
// are along those axes. Throws if the normal is zero.
Wall make_wall(const std::string& name, const Vec3& centre, const Vec3& normal, const Vec3& u_hint,
               double half_u, double half_v);

}  // namespace crushbox
