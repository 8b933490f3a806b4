// `ballast export IN OUT`: converts a shape set between formats (chosen by extension), or writes a
// VTK file for ParaView.
#include <filesystem>
#include <iostream>

#include "../commands.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/io/vtk.h"

namespace ballast::cli {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int run(Args& args) {
  const std::string units = args.value_or("units", "m");
  args.finish();
  if (args.positionals().size() != 2) throw CliError("expected IN and OUT (see --help)");
  if (units != "m" && units != "mm") throw CliError("--units: expected m or mm, got '" + units + "'");
  const std::string& in = args.positionals()[0];
  const std::string& out = args.positionals()[1];
  io::check_output_file(out);  // before reading: a folder or a missing folder as OUT is bad usage
  std::error_code same_ec;
  if (std::filesystem::exists(out) && std::filesystem::equivalent(in, out, same_ec))
    throw CliError("OUT " + out + " is the input file itself: write the export to another file");
  const io::ShapeSet set = io::read_shapes_any(in);
  if (ends_with(out, ".vtp")) {
    std::vector<ConvexPolyhedron> shapes;
    for (const auto& e : set.shapes) shapes.push_back(e.shape);
    io::write_vtp(shapes, out);
  } else if (ends_with(out, ".shapes.json")) {
    io::write_shape_set(set, out, units);
  } else {
    if (units != "m") throw CliError("--units applies to .shapes.json output only");
    io::write_shapes_any(set, out);
  }
  std::cout << "wrote " << set.shapes.size() << " shape" << (set.shapes.size() == 1 ? "" : "s") << " to " << out << "\n";
  return 0;
}

}  // namespace

const Command kExport{"export", "convert shapes between formats (.shapes.json .off .obj .stl .txt .vtp)",
                      "usage: ballast export IN OUT [--units m|mm]\n\n"
                      "Reads IN and writes OUT in the format of OUT's extension: .shapes.json (native set, with\n"
                      "provenance; --units chooses the stored length unit, default m), .off/.obj/.stl (one shape\n"
                      "only; binary STL is float32), .txt (Yade textPolyhedra, for ymport.textPolyhedra) or .vtp\n"
                      "(VTK PolyData for ParaView). The output appears complete or not at all.\n",
                      run,
                      {}};

}  // namespace ballast::cli
