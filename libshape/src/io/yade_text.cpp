#include "ballast/shape/io/yade_text.h"

#include <limits>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/text_reader.h"

namespace ballast::io {

std::vector<YadeBody> read_yade_text(const std::string& path) {
  TextReader in(path, read_input_file(path));
  std::vector<YadeBody> bodies;
  while (in.next()) {
    const int header_line = in.line_number();
    if (in.size() != 3) in.fail("expected a polyhedron header 'id nvertices nfaces', got " + std::to_string(in.size()) + " tokens");
    const long long id = in.integer(0, "polyhedron id");
    const long long nv = in.integer(1, "vertex count");
    const long long nf = in.integer(2, "face count");
    if (id < std::numeric_limits<int>::min() || id > std::numeric_limits<int>::max()) in.fail("the polyhedron id is out of range");
    if (nv < 4) in.fail("polyhedron " + std::to_string(id) + " has " + std::to_string(nv) + " vertices, expected at least 4");
    if (nf < 0) in.fail("polyhedron " + std::to_string(id) + " has a negative face count");
    const std::string body = "polyhedron " + std::to_string(id);
    // Untrusted counts: capped; vertices are read line by line until the file runs out.
    const std::string where = path + ":" + std::to_string(header_line) + ": " + body;
    check_claimed_count(where, static_cast<uint64_t>(nv), "vertices", 0, 0);
    check_claimed_count(where, static_cast<uint64_t>(nf), "faces", 0, 0);

    std::vector<Vec3> vertices;
    for (long long v = 0; v < nv; ++v) {
      in.expect_line("vertex " + std::to_string(v) + " of the " + std::to_string(nv) + " of " + body);
      in.expect_count(0, 3, "coordinates");
      vertices.push_back(in.point(0));
    }
    for (long long f = 0; f < nf; ++f) {
      in.expect_line("face " + std::to_string(f) + " of the " + std::to_string(nf) + " of " + body);
      if (in.size() < 3) in.fail("a face of " + body + " has " + std::to_string(in.size()) + " vertices, expected at least 3");
      for (size_t k = 0; k < in.size(); ++k) {
        const long long i = in.integer(k, "vertex index");
        if (i < 0 || i >= nv)
          in.fail("vertex index " + std::to_string(i) + " out of range, expected 0 to " + std::to_string(nv - 1) +
                  " for " + body);
      }
    }
    // The hull's faces are then passed through from_mesh, as the native reader does, so that the
    // same pack read from either format is the same polyhedra bit for bit (same fitted planes).
    bodies.push_back({static_cast<int>(id), with_file_context(where, [&] {
                        const auto hull = ConvexPolyhedron::from_points(vertices);
                        return ConvexPolyhedron::from_mesh(hull.vertices(), hull.faces());
                      })});
  }
  return bodies;
}

void write_yade_text(const std::vector<YadeBody>& bodies, const std::string& path) {
  for (const YadeBody& b : bodies)
    if (b.shape.empty()) throw IoError("cannot write " + path + ": polyhedron " + std::to_string(b.id) + " is empty");
  write_file_atomically(path, [&](std::ostream& out) {
    // ymport.textPolyhedra looks at the first character of every line's first token: a blank line makes
    // it fail, so the header is '#' lines only and the body has no empty lines.
    out << "# Yade textPolyhedra, written by ballast " BALLAST_VERSION "; world coordinates in metres.\n"
           "# Per polyhedron: 'id nvertices nfaces', then one 'x y z' line per vertex,\n"
           "# then one line of 0-based vertex indices per face (counter-clockwise seen from outside).\n";
    for (const YadeBody& b : bodies) {
      out << b.id << ' ' << b.shape.num_vertices() << ' ' << b.shape.num_faces() << '\n';
      for (const Vec3& v : b.shape.vertices()) {
        write_exact(out, v);
        out << '\n';
      }
      for (int f = 0; f < b.shape.num_faces(); ++f) {
        const char* separator = "";
        for (int i : b.shape.face(f)) out << separator << i, separator = " ";
        out << '\n';
      }
    }
  });
}

}  // namespace ballast::io
