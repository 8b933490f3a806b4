// A side view of a sample (x right, z up) as inline SVG: faces painted far to near, shaded by their
// normal; the driven plate in blue, walls left out.
#pragma once
#include <string>

#include "ballast/sim/world.h"

namespace ballast::output {

std::string sample_svg(const sim::World& w, int width_px, const std::string& title);

}  // namespace ballast::output
