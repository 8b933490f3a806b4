#include "ballast/shape/io/vtk.h"

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/number_text.h"

namespace ballast::io {

namespace {

std::string xml_attribute(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// Writes `count` values, a few per line, inside an ascii DataArray element.
template <class Value>
void data_array(std::ostream& out, const char* attributes, size_t count, Value&& value) {
  out << "        <DataArray " << attributes << " format=\"ascii\">\n";
  for (size_t i = 0; i < count; ++i) {
    out << (i % 6 == 0 ? "          " : " ");
    value(i);
    if (i % 6 == 5 || i + 1 == count) out << '\n';
  }
  out << "        </DataArray>\n";
}

}  // namespace

void write_vtp(const std::vector<ConvexPolyhedron>& shapes, const std::string& path, const std::vector<int>* ids) {
  if (ids && ids->size() != shapes.size())
    throw IoError("cannot write " + path + ": " + std::to_string(ids->size()) + " ids for " +
                  std::to_string(shapes.size()) + " polyhedra");
  // Flattened once so that each array below is a simple loop over points or cells.
  std::vector<const Vec3*> points;
  std::vector<long long> connectivity, offsets;
  std::vector<int> body_of_cell;
  for (size_t b = 0; b < shapes.size(); ++b) {
    const long long base = static_cast<long long>(points.size());
    for (const Vec3& v : shapes[b].vertices()) points.push_back(&v);
    for (int f = 0; f < shapes[b].num_faces(); ++f) {
      for (int i : shapes[b].face(f)) connectivity.push_back(base + i);
      offsets.push_back(static_cast<long long>(connectivity.size()));
      body_of_cell.push_back(static_cast<int>(b));
    }
  }
  write_file_atomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <PolyData>\n"
        << "    <Piece NumberOfPoints=\"" << points.size()
        << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"" << offsets.size()
        << "\">\n      <CellData Scalars=\"body_id\">\n";
    data_array(out, "type=\"Int32\" Name=\"body_id\"", body_of_cell.size(), [&](size_t c) {
      const int b = body_of_cell[c];
      out << (ids ? (*ids)[b] : b);
    });
    data_array(out, "type=\"Float64\" Name=\"volume_m3\"", body_of_cell.size(),
               [&](size_t c) { write_exact(out, shapes[body_of_cell[c]].volume()); });
    out << "      </CellData>\n      <Points>\n";
    data_array(out, "type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"", points.size(),
               [&](size_t p) { write_exact(out, *points[p]); });
    out << "      </Points>\n      <Polys>\n";
    data_array(out, "type=\"Int64\" Name=\"connectivity\"", connectivity.size(), [&](size_t i) { out << connectivity[i]; });
    data_array(out, "type=\"Int64\" Name=\"offsets\"", offsets.size(), [&](size_t i) { out << offsets[i]; });
    out << "      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  });
}

void write_pvd(const std::vector<std::pair<double, std::string>>& time_and_files, const std::string& path) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <Collection>\n";
    for (const auto& [time, file] : time_and_files)
      out << "    <DataSet timestep=\"" << exact_decimal(time) << "\" group=\"\" part=\"0\" file=\""
          << xml_attribute(file) << "\"/>\n";
    out << "  </Collection>\n</VTKFile>\n";
  });
}

}  // namespace ballast::io
