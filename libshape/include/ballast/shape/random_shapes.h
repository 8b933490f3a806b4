// Random convex polyhedra and rotations, for tests, benchmarks and synthetic scans. Draws use only
// the raw 64-bit output of std::mt19937_64 (never std:: distributions, whose results differ between
// standard libraries), so a seed gives the same shapes everywhere. Every draw is its own statement:
// C++ leaves the order in which a call's arguments are evaluated unspecified (gcc goes right to left,
// clang left to right), so `Vec3(uniform01(rng), uniform01(rng), uniform01(rng))` is a different
// vector under each compiler. The vector draws below fix the order: z, then y, then x.
#pragma once
#include <random>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

using Rng = std::mt19937_64;

double uniform01(Rng& rng);  // [0, 1), 53 random bits
double standard_normal(Rng& rng);
Vec3 uniform01_vec3(Rng& rng);        // each coordinate uniform01, drawn z, y, x
Vec3 standard_normal_vec3(Rng& rng);  // each coordinate standard_normal, drawn z, y, x
Vec3 random_unit_vector(Rng& rng);
// Uniformly distributed rotation (Haar measure): a normalised quaternion of four Gaussians.
Quat random_rotation(Rng& rng);

// Intersection of `faces` planes tangent to the unit sphere at random directions (every plane makes a
// face, so the face count is exact), then scaled by `semi_axes`. Redraws until bounded and not more
// than 3x (8x below 8 faces) as far from the centre as its inscribed sphere; faces >= 4.
ConvexPolyhedron random_tangent_polyhedron(Rng& rng, int faces, const Vec3& semi_axes = Vec3::Ones());

}  // namespace ballast
