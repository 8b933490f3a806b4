// Stage 3 of the Voronoi generator: form by anisotropic scaling of a cell.
//
// A rock draws two imposed aspect ratios, elongation e = I/L and flatness f = S/I (Zingg), each
// uniform on its range, and the cell is scaled by (1, e, e·f) along its own principal axes of inertia
// (longest axis first). The measured ratios of the rock then scatter around the imposed ones, because
// Voronoi cells are not spheres. Defaults (Zingg's class boundary is 2/3):
//   equant:    I/L ~ U(0.70, 1.00), S/I ~ U(0.70, 1.00)
//   flat:      I/L ~ U(0.70, 1.00), S/I ~ U(0.40, 0.60)
//   elongated: I/L ~ U(0.40, 0.60), S/I ~ U(0.70, 1.00)
//   mixed:R    each rock flat with probability R, equant otherwise (Bernoulli per rock).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/shape/random_shapes.h"

namespace ballast::generate {

enum class FormClass { equant, flat, elongated };
const char* form_name(FormClass c);

struct AspectRange {
  double lo = 0.7, hi = 1.0;  // 0 < lo <= hi <= 1
};

struct FormDistribution {
  AspectRange elongation;  // I/L
  AspectRange flatness;    // S/I
};

struct FormSpec {
  enum class Kind { equant, flat, elongated, mixed } kind = Kind::equant;
  double flat_fraction = 0.0;  // mixed only: probability that a rock is flat
  FormDistribution equant{{0.70, 1.00}, {0.70, 1.00}};
  FormDistribution flat{{0.70, 1.00}, {0.40, 0.60}};
  FormDistribution elongated{{0.40, 0.60}, {0.70, 1.00}};
};

// "equant", "flat", "elongated" or "mixed:RATIO" with RATIO in [0, 1] (the flat fraction).
// Errors: std::invalid_argument with a one-line message saying what was expected.
FormSpec parse_form_spec(const std::string& text);
// Checks every range (0 < lo <= hi <= 1) and the flat fraction; std::invalid_argument naming it.
void validate_form_spec(const FormSpec& spec);
std::string form_spec_text(const FormSpec& spec);  // inverse of parse_form_spec
nlohmann::json to_json(const FormSpec& spec);      // the spec with every distribution

struct FormDraw {
  FormClass form = FormClass::equant;
  double elongation = 1.0;  // imposed I/L
  double flatness = 1.0;    // imposed S/I
};

// Draws in a fixed order (class for mixed, then e, then f) so outputs are reproducible.
FormDraw draw_form(const FormSpec& spec, Rng& rng);

// The linear map scaling by (1, e, e·f) along the principal axes (columns of `axes`, longest first).
Mat3 form_scaling(const Mat3& axes_longest_first, const FormDraw& draw);

}  // namespace ballast::generate
