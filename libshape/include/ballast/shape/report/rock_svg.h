// A picture of one rock as an SVG element: orthographic projection, the faces turned to the viewer
// drawn far to near (painter's order), flat shading by the face normal against a fixed light.
// A rendering for galleries, not a plot.
#pragma once
#include <string>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast::report {

// A fixed oblique view (rotation from the rock's frame to the viewer's: x right, y up, z toward the viewer).
Mat3 default_view();

// The rock is centred on its centroid and scaled to fill size_px (its largest distance from the
// centroid maps to 46 % of the side), so every picture shows form, not size. base_color "#rrggbb".
std::string rock_svg(const ConvexPolyhedron& rock, int size_px = 160, const Mat3& view = default_view(),
                     const std::string& base_color = "#a89f91");

}  // namespace ballast::report
