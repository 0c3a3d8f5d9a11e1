#include <gtest/gtest.h>
#include "crushbox/core/simulation.hpp"
using namespace crushbox;
TEST(Smoke, TwoSpheres) {
  Simulation s;
  ParticleInit a; a.radius = 2.5e-3; a.position = Vec3(0,0,0); a.velocity = Vec3(0.1,0,0);
  ParticleInit b = a; b.position = Vec3(5.1e-3,0,0); b.velocity = Vec3(-0.1,0,0);
  s.particles.add(a); s.particles.add(b);
  s.params.dt = 1e-8;
  s.init();
  s.run(100000);
  EXPECT_NEAR(s.particles.v[s.particles.index_of(0)].x(), -0.1, 1e-3);
}
