// The random draws behind every seed: the same numbers under every compiler.
#include <catch2/catch.hpp>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/random_shapes.h"

using namespace ballast;

// The values below are gcc's: with the draws in one call's arguments clang produced other vectors,
// other rotations and so other rocks for the same seed (and a crush test that did not break). The
// order is now fixed in the code (z, then y, then x); a change of it changes every seed's output.
TEST_CASE("a seed gives the same vectors, rotations and rocks under every compiler", "[kernel][random]") {
  Rng a(1);
  const Vec3 u = uniform01_vec3(a);
  CHECK(u == Vec3(0x1.ce0b479deb99p-2, 0x1.175c928118c7cp-3, 0x1.122deafddb434p-3));
  Rng b(1);
  const Vec3 g = standard_normal_vec3(b);
  CHECK(g == Vec3(0x1.94108d1f8799fp-1, 0x1.16007c53e018dp+0, 0x1.676a93ccea5p-2));
  Rng c(1);
  const Quat q = random_rotation(c);
  CHECK(q.coeffs() == Quat(0x1.2cb9a1de5d49ap-1, 0x1.d75dc1d5c7ceep-2, 0x1.444e69054414ap-1, 0x1.a347fd8fe0c47p-3).coeffs());
  generate::GeneratorSettings s;
  s.count = 1;
  s.seed = 4;
  const ConvexPolyhedron rock = generate::generate_rocks(s).front().shape;
  REQUIRE(rock.num_vertices() == 36);
  CHECK(rock.vertices()[0] == Vec3(0x1.2d8d4fcaac1f3p-6, -0x1.648c88291456p-8, -0x1.bd6a6a298d9bap-7));
}
