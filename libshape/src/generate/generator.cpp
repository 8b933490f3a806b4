#include "ballast/shape/generate/generator.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/generate/voronoi_cells.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/random_shapes.h"
#include "ballast/shape/shape_stats/sieve_size.h"

namespace ballast::generate {
namespace {

// Principal axes of the solid cell (vertices relative to its centroid), longest first: the
// eigenvectors of the second-moment tensor by signed tetrahedra from the centroid.
Mat3 principal_axes_longest_first(const std::vector<Vec3>& p, const std::vector<std::vector<int>>& faces) {
  Mat3 m = Mat3::Zero();
  for (const auto& loop : faces)
    for (size_t k = 1; k + 1 < loop.size(); ++k) {
      const Vec3 &a = p[loop[0]], &b = p[loop[k]], &c = p[loop[k + 1]];
      const double t = a.dot(b.cross(c));
      const Vec3 s = a + b + c;
      m += t * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
  Eigen::SelfAdjointEigenSolver<Mat3> eig(m);  // ascending: the largest second moment is the longest axis
  Mat3 axes;
  axes << eig.eigenvectors().col(2), eig.eigenvectors().col(1), eig.eigenvectors().col(0);
  return axes;
}

}  // namespace

double max_mass_kg(const GeneratorSettings& s) {
  return static_cast<double>(kMaxRocks) * s.density_kg_m3 * s.sieve_upper_m * s.sieve_upper_m * s.sieve_upper_m;
}

void validate_settings(const GeneratorSettings& s) {
  if ((s.count > 0) == (s.mass_kg > 0.0))
    throw std::invalid_argument("give exactly one of count (a positive integer) and mass_kg (a positive mass)");
  if (s.count < 0) throw std::invalid_argument("count: expected a positive integer, got " + std::to_string(s.count));
  if (!(s.mass_kg >= 0.0) || !std::isfinite(s.mass_kg))
    throw std::invalid_argument("mass: expected a positive number of kg, got " + io::exact_decimal(s.mass_kg));
  if (!(s.sieve_lower_m > 0.0) || !std::isfinite(s.sieve_upper_m))
    throw std::invalid_argument("grading: the lower sieve must be positive");
  if (!(s.sieve_lower_m < s.sieve_upper_m))
    throw std::invalid_argument("grading: expected lower sieve < upper sieve, got " +
                                io::exact_decimal(s.sieve_lower_m * 1e3) + " mm / " +
                                io::exact_decimal(s.sieve_upper_m * 1e3) + " mm");
  if (s.count > kMaxRocks)
    throw std::invalid_argument("count: expected at most " + std::to_string(kMaxRocks) + " rocks per set, got " +
                                std::to_string(s.count));
  if (s.mass_kg > max_mass_kg(s))
    throw std::invalid_argument("mass: expected at most " + io::exact_decimal(max_mass_kg(s)) + " kg (" +
                                std::to_string(kMaxRocks) + " rocks of the upper sieve size), got " +
                                io::exact_decimal(s.mass_kg));
  validate_form_spec(s.form);
  validate_chip_settings(s.chips);
  if (!(s.hard_core_ratio >= 0.0 && s.hard_core_ratio <= kMaxHardCoreRatio))
    throw std::invalid_argument("hard-core ratio: expected 0 to 0.85, got " + io::exact_decimal(s.hard_core_ratio));
  if (!(s.density_kg_m3 > 0.0) || !std::isfinite(s.density_kg_m3))
    throw std::invalid_argument("density: expected a positive number of kg/m^3, got " +
                                io::exact_decimal(s.density_kg_m3));
  if (s.batch_nuclei < 64)
    throw std::invalid_argument("batch nuclei: expected at least 64, got " + std::to_string(s.batch_nuclei));
  if (s.min_vertices < 4)
    throw std::invalid_argument("min vertices: expected at least 4, got " + std::to_string(s.min_vertices));
  if (!(s.min_thickness_ratio >= 0.0 && s.min_thickness_ratio < 1.0))
    throw std::invalid_argument("min thickness ratio: expected 0 <= S/L < 1, got " +
                                io::exact_decimal(s.min_thickness_ratio));
}

nlohmann::json to_json(const GeneratorSettings& s) {
  nlohmann::json j = {
      {"method", "periodic Voronoi tessellation of hard-core nuclei (voro++), one rock per cell"},
      {"grading_mm", {s.sieve_lower_m * 1e3, s.sieve_upper_m * 1e3}},
      {"sieve_size",
       "intermediate extent of the minimal-width box (face-normal minimal width, then the "
       "projection's exact minimal width); rock passes the upper sieve, retained on the lower"},
      {"sizing", "uniform random sieve size in [lower, upper), by rescaling"},
      {"form", to_json(s.form)},
      {"hard_core_ratio", s.hard_core_ratio},
      {"hard_core_process", "random sequential addition, periodic cube, unit number density"},
      {"rotation", "uniform (Haar) random rotation"},
      {"chipping", to_json(s.chips)},
      {"density_kg_m3", s.density_kg_m3},
      {"batch_nuclei", s.batch_nuclei},
      {"reject", {{"min_vertices", s.min_vertices}, {"min_thickness_ratio_S_over_L", s.min_thickness_ratio}}},
      {"seed", s.seed},
      {"rng", "std::mt19937_64, raw 64-bit draws only"}};
  if (s.count > 0)
    j["count"] = s.count;
  else
    j["mass_kg"] = s.mass_kg;
  return j;
}

nlohmann::json GeneratorReport::to_json() const {
  return {{"batches", batches},
          {"cells_drawn", cells_drawn},
          {"accepted", accepted},
          {"rejected",
           {{"too_few_vertices", rejected_too_few_vertices},
            {"sliver", rejected_sliver},
            {"invalid_mesh", rejected_invalid_mesh},
            {"outside_grading", rejected_grading}}},
          {"forms", {{"equant", equant}, {"flat", flat}, {"elongated", elongated}}},
          {"chips", {{"cut", chips}, {"faces_kept", chip_faces}}},
          {"total_mass_kg", total_mass_kg}};
}

std::vector<GeneratedRock> generate_rocks(const GeneratorSettings& s, GeneratorReport* report_out) {
  validate_settings(s);
  GeneratorReport report;
  std::vector<GeneratedRock> rocks;
  if (s.count > 0) rocks.reserve(static_cast<size_t>(s.count));
  Rng rng(s.seed);
  // Targets strictly inside the interval, so rounding in the final scaling cannot leave it.
  const double lo = s.sieve_lower_m * (1.0 + 1e-9), hi = s.sieve_upper_m * (1.0 - 1e-9);
  auto done = [&] { return s.count > 0 ? report.accepted >= s.count : report.total_mass_kg >= s.mass_kg; };

  std::vector<Vec3> p;
  std::vector<Chip> chip_list;
  while (!done()) {
    // Only mass mode can get here (count <= kMaxRocks): unusually light rocks; stop rather than grow.
    if (report.accepted >= kMaxRocks)
      throw std::invalid_argument("mass: " + std::to_string(kMaxRocks) + " rocks weigh only " +
                                  io::exact_decimal(report.total_mass_kg) + " kg, less than the " +
                                  io::exact_decimal(s.mass_kg) + " kg asked for (the cap on rocks per set)");
    if (report.cells_drawn > 10000 + 100 * report.accepted)
      throw GeometryError("generator: " + std::to_string(report.cells_drawn) + " cells drawn but only " +
                          std::to_string(report.accepted) +
                          " accepted (rejected: " + std::to_string(report.rejected_too_few_vertices) +
                          " too few vertices, " + std::to_string(report.rejected_sliver) + " slivers, " +
                          std::to_string(report.rejected_invalid_mesh) + " invalid meshes, " +
                          std::to_string(report.rejected_grading) + " outside the grading)");
    const Nuclei nuclei = sample_hard_core_nuclei(rng, s.batch_nuclei, s.hard_core_ratio);
    ++report.batches;
    for_each_periodic_voronoi_cell(nuclei.points, nuclei.side, [&](const VoronoiCell& cell) {
      ++report.cells_drawn;
      if (static_cast<int>(cell.vertices.size()) < s.min_vertices) {
        ++report.rejected_too_few_vertices;
        return true;
      }
      p.resize(cell.vertices.size());
      for (size_t i = 0; i < p.size(); ++i) p[i] = cell.vertices[i] - cell.centroid;
      const FormDraw form = draw_form(s.form, rng);
      const Quat rotation = random_rotation(rng);
      const double target_m = lo + (hi - lo) * uniform01(rng);
      const Mat3 map = rotation.toRotationMatrix() * form_scaling(principal_axes_longest_first(p, cell.faces), form);
      for (Vec3& x : p) x = map * x;
      // Chip draws: a stream of their own per cell, so the main stream (and every rock's cell, form,
      // rotation and size) is the same whatever the chip settings.
      int chips = 0, chip_faces = 0;
      if (s.chips.enabled()) {
        ChipStream stream(s.seed, static_cast<std::uint64_t>(report.cells_drawn - 1));
        chips = draw_chip_count(s.chips, stream);
        chip_list.resize(static_cast<size_t>(chips));
        for (Chip& c : chip_list) c = draw_chip(s.chips, stream);
      }
      GeneratedRock rock;
      SieveBox box;
      if (chips == 0) {
        box = minimal_width_box(p, cell.faces);
        if (box.small_m < s.min_thickness_ratio * box.large_m) {
          ++report.rejected_sliver;
          return true;
        }
        const double scale = target_m / box.intermediate_m;
        for (Vec3& x : p) x *= scale;
        try {
          rock.shape = ConvexPolyhedron::from_mesh(p, cell.faces);
        } catch (const GeometryError&) {
          ++report.rejected_invalid_mesh;
          return true;
        }
        rock.sieve_size_m = box.intermediate_m * scale;
      } else {
        ConvexPolyhedron chipped;
        try {
          chipped = chip_corners(ConvexPolyhedron::from_mesh(p, cell.faces), chip_list, &chip_faces);
          chipped = chipped.translated(-chipped.centroid());
        } catch (const GeometryError&) {
          ++report.rejected_invalid_mesh;
          return true;
        }
        box = minimal_width_box(chipped);
        if (box.small_m < s.min_thickness_ratio * box.large_m) {
          ++report.rejected_sliver;
          return true;
        }
        const double scale = target_m / box.intermediate_m;
        rock.shape = chipped.scaled(Vec3::Constant(scale));
        rock.sieve_size_m = box.intermediate_m * scale;
      }
      // The sieve size scales exactly with the rock, so it is not recomputed on the final shape (that
      // would double the box's cost); the targets sit 1e-9 inside the interval to absorb rounding,
      // and the tests recompute it for every rock.
      if (!(rock.sieve_size_m >= s.sieve_lower_m && rock.sieve_size_m < s.sieve_upper_m)) {
        ++report.rejected_grading;
        return true;
      }
      rock.chips = chips;
      report.chips += chips;
      report.chip_faces += chip_faces;
      rock.form = form;
      rock.mass_kg = rock.shape.volume() * s.density_kg_m3;
      ++report.accepted;
      report.total_mass_kg += rock.mass_kg;
      ++(form.form == FormClass::flat     ? report.flat
         : form.form == FormClass::equant ? report.equant
                                          : report.elongated);
      rocks.push_back(std::move(rock));
      return !done();
    });
  }
  if (report_out) *report_out = report;
  return rocks;
}

io::ShapeSet make_shape_set(const std::vector<GeneratedRock>& rocks, const GeneratorSettings& settings,
                            const GeneratorReport& report) {
  io::ShapeSet set;
  set.provenance = io::make_provenance();
  set.provenance["created_utc"] = nullptr;
  set.provenance["generator"] = to_json(settings);
  set.provenance["result"] = report.to_json();
  set.shapes.reserve(rocks.size());
  char name[32];
  for (size_t i = 0; i < rocks.size(); ++i) {
    const GeneratedRock& r = rocks[i];
    std::snprintf(name, sizeof name, "rock_%06zu", i + 1);
    nlohmann::json attributes = {{"form", form_name(r.form.form)},
                                 {"imposed_elongation_I_over_L", r.form.elongation},
                                 {"imposed_flatness_S_over_I", r.form.flatness},
                                 {"sieve_size_m", r.sieve_size_m},
                                 {"mass_kg", r.mass_kg}};
    if (settings.chips.enabled()) attributes["chips"] = r.chips;
    set.shapes.push_back({name, r.shape, std::move(attributes)});
  }
  return set;
}

}  // namespace ballast::generate
