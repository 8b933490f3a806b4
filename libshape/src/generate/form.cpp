#include "ballast/shape/generate/form.h"

#include <cmath>
#include <stdexcept>

#include "ballast/shape/io/number_text.h"

namespace ballast::generate {
namespace {

double draw_in(const AspectRange& r, Rng& rng) { return r.lo + (r.hi - r.lo) * uniform01(rng); }

void check_range(const AspectRange& r, const std::string& what) {
  if (!(r.lo > 0.0 && r.lo <= r.hi && r.hi <= 1.0))
    throw std::invalid_argument(what + ": expected 0 < lo <= hi <= 1, got " + io::exact_decimal(r.lo) + ".." +
                                io::exact_decimal(r.hi));
}

nlohmann::json range_json(const AspectRange& r) { return {r.lo, r.hi}; }

nlohmann::json distribution_json(const FormDistribution& d) {
  return {{"elongation_I_over_L_uniform", range_json(d.elongation)},
          {"flatness_S_over_I_uniform", range_json(d.flatness)}};
}

}  // namespace

const char* form_name(FormClass c) {
  switch (c) {
    case FormClass::equant:
      return "equant";
    case FormClass::flat:
      return "flat";
    case FormClass::elongated:
      return "elongated";
  }
  return "?";
}

FormSpec parse_form_spec(const std::string& text) {
  FormSpec spec;
  if (text == "equant") {
    spec.kind = FormSpec::Kind::equant;
  } else if (text == "flat") {
    spec.kind = FormSpec::Kind::flat;
  } else if (text == "elongated") {
    spec.kind = FormSpec::Kind::elongated;
  } else if (text.rfind("mixed:", 0) == 0) {
    const std::string ratio = text.substr(6);
    size_t used = 0;
    double r = 0.0;
    try {
      r = std::stod(ratio, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (ratio.empty() || used != ratio.size() || !std::isfinite(r))
      throw std::invalid_argument("expected mixed:RATIO with RATIO a number from 0 to 1, got '" + text + "'");
    if (!(r >= 0.0 && r <= 1.0))
      throw std::invalid_argument("mixed:RATIO: the flat fraction must be from 0 to 1, got " + ratio);
    spec.kind = FormSpec::Kind::mixed;
    spec.flat_fraction = r;
  } else {
    throw std::invalid_argument("expected equant, flat, elongated or mixed:RATIO (flat fraction 0..1), got '" + text +
                                "'");
  }
  return spec;
}

void validate_form_spec(const FormSpec& spec) {
  if (!(spec.flat_fraction >= 0.0 && spec.flat_fraction <= 1.0))
    throw std::invalid_argument("flat fraction: expected 0 to 1, got " + io::exact_decimal(spec.flat_fraction));
  check_range(spec.equant.elongation, "equant elongation I/L");
  check_range(spec.equant.flatness, "equant flatness S/I");
  check_range(spec.flat.elongation, "flat elongation I/L");
  check_range(spec.flat.flatness, "flat flatness S/I");
  check_range(spec.elongated.elongation, "elongated elongation I/L");
  check_range(spec.elongated.flatness, "elongated flatness S/I");
}

std::string form_spec_text(const FormSpec& spec) {
  switch (spec.kind) {
    case FormSpec::Kind::equant:
      return "equant";
    case FormSpec::Kind::flat:
      return "flat";
    case FormSpec::Kind::elongated:
      return "elongated";
    case FormSpec::Kind::mixed: {
      nlohmann::json r = spec.flat_fraction;  // shortest round-trip decimal
      return "mixed:" + r.dump();
    }
  }
  return "?";
}

nlohmann::json to_json(const FormSpec& spec) {
  nlohmann::json j = {{"spec", form_spec_text(spec)},
                      {"scaling", "(1, I/L, I/L * S/I) along the cell's principal axes of inertia, longest first"}};
  switch (spec.kind) {
    case FormSpec::Kind::equant:
      j["equant"] = distribution_json(spec.equant);
      break;
    case FormSpec::Kind::flat:
      j["flat"] = distribution_json(spec.flat);
      break;
    case FormSpec::Kind::elongated:
      j["elongated"] = distribution_json(spec.elongated);
      break;
    case FormSpec::Kind::mixed:
      j["flat_fraction"] = spec.flat_fraction;
      j["flat_fraction_rule"] = "Bernoulli per rock";
      j["equant"] = distribution_json(spec.equant);
      j["flat"] = distribution_json(spec.flat);
      break;
  }
  return j;
}

FormDraw draw_form(const FormSpec& spec, Rng& rng) {
  FormDraw d;
  switch (spec.kind) {
    case FormSpec::Kind::equant:
      d.form = FormClass::equant;
      break;
    case FormSpec::Kind::flat:
      d.form = FormClass::flat;
      break;
    case FormSpec::Kind::elongated:
      d.form = FormClass::elongated;
      break;
    case FormSpec::Kind::mixed:
      d.form = uniform01(rng) < spec.flat_fraction ? FormClass::flat : FormClass::equant;
      break;
  }
  const FormDistribution& dist = d.form == FormClass::flat     ? spec.flat
                                 : d.form == FormClass::equant ? spec.equant
                                                               : spec.elongated;
  d.elongation = draw_in(dist.elongation, rng);
  d.flatness = draw_in(dist.flatness, rng);
  return d;
}

Mat3 form_scaling(const Mat3& axes, const FormDraw& draw) {
  const Vec3 factors(1.0, draw.elongation, draw.elongation * draw.flatness);
  return axes * factors.asDiagonal() * axes.transpose();
}

}  // namespace ballast::generate
