#include "crushbox/core/wall.hpp"

#include <stdexcept>

namespace crushbox {

Wall make_wall(const std::string& name, const Vec3& centre, const Vec3& normal, const Vec3& u_hint,
               double half_u, double half_v) {
  if (normal.norm() == 0.0) throw std::invalid_argument("wall '" + name + "': normal is zero");
  Wall w;
  w.name = name;
  w.centre = centre;
  w.normal = normal.normalized();
  Vec3 u = u_hint - u_hint.dot(w.normal) * w.normal;
  if (u.norm() < 1e-12) {  // hint parallel to the normal: pick any perpendicular axis
    u = std::abs(w.normal.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    u -= u.dot(w.normal) * w.normal;
  }
  w.u = u.normalized();
  w.v = w.normal.cross(w.u);
  w.half_u = half_u;
  w.half_v = half_v;
  return w;
}

}  // namespace crushbox
