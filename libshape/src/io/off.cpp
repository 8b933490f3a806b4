#include "ballast/shape/io/off.h"

#include <algorithm>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/text_reader.h"

namespace ballast::io {

namespace {

long long count(const TextReader& in, size_t i, const char* what) {
  long long n = in.integer(i, what);
  if (n < 0) in.fail(std::string("the ") + what + " is " + std::to_string(n) + ", expected a count >= 0");
  return n;
}

}  // namespace

PolygonMesh read_off_mesh(const std::string& path, NonFinite non_finite) {
  TextReader in(path, read_input_file(path));
  if (!in.next()) in.fail("empty file, expected an OFF header or the vertex and face counts");
  size_t first = 0;
  // COFF, NOFF and CNOFF put colours and normals after a vertex's x y z: those are skipped.
  const bool extended = in[0] == "COFF" || in[0] == "NOFF" || in[0] == "CNOFF";
  if (in[0] == "OFF" || extended) {
    if (in.size() == 1) in.expect_line("the vertex, face and edge counts");
    else first = 1;
  }
  if (in.size() - first < 2 || in.size() - first > 3)
    in.fail("expected the counts 'nvertices nfaces [nedges]', got " + std::to_string(in.size() - first) + " tokens");
  const long long nv = count(in, first, "vertex count");
  const long long nf = count(in, first + 1, "face count");
  // The counts are untrusted: capped, and what is reserved for them is what the bytes can hold (the
  // shortest vertex line is "0 0 0\n", the shortest face "3 0 1 2\n"); a lying count then ends in
  // "unexpected end of file" once the lines run out.
  const std::string where = path + ":" + std::to_string(in.line_number());
  check_claimed_count(where, static_cast<uint64_t>(nv), "vertices", 0, 0);
  check_claimed_count(where, static_cast<uint64_t>(nf), "faces", 0, 0);

  PolygonMesh mesh;
  mesh.vertices.reserve(reserve_for(static_cast<uint64_t>(nv), 6, in.remaining()));
  for (long long v = 0; v < nv; ++v) {
    in.expect_line("vertex " + std::to_string(v) + " of " + std::to_string(nv));
    if (extended && in.size() > 3) in.expect_count(0, in.size(), "coordinates");
    else in.expect_count(0, 3, "coordinates");
    mesh.vertices.push_back(in.point(0, {}, non_finite == NonFinite::Accept));
  }
  mesh.faces.reserve(reserve_for(static_cast<uint64_t>(nf), 8, in.remaining()));
  for (long long f = 0; f < nf; ++f) {
    in.expect_line("face " + std::to_string(f) + " of " + std::to_string(nf));
    const long long n = in.integer(0, "face's vertex count");
    if (n < 3) in.fail("a face has " + std::to_string(n) + " vertices, expected at least 3");
    // Tokens after the n indices are an optional colour, which OFF allows and we do not need.
    if (static_cast<long long>(in.size()) - 1 < n)
      in.fail("expected " + std::to_string(n) + " vertex indices, got " + std::to_string(in.size() - 1));
    std::vector<int>& face = mesh.faces.emplace_back();
    for (long long k = 1; k <= n; ++k) {
      const long long i = in.integer(k, "vertex index");
      if (i < 0 || i >= nv)
        in.fail("vertex index " + std::to_string(i) + " out of range, expected 0 to " + std::to_string(nv - 1));
      face.push_back(static_cast<int>(i));
    }
  }
  if (in.next()) in.fail("unexpected data after the last face, expected the end of the file (wrong counts?)");
  return mesh;
}

ConvexPolyhedron read_off(const std::string& path) {
  PolygonMesh mesh = read_off_mesh(path);
  return with_file_context(path, [&] { return ConvexPolyhedron::from_mesh(std::move(mesh.vertices), mesh.faces); });
}

void write_off(const ConvexPolyhedron& shape, const std::string& path) {
  if (shape.empty()) throw IoError("cannot write " + path + ": the polyhedron is empty");
  write_file_atomically(path, [&](std::ostream& out) {
    // No comment line: not every OFF reader skips comments.
    out << "OFF\n";
    out << shape.num_vertices() << ' ' << shape.num_faces() << ' ' << shape.num_edges() << '\n';
    for (const Vec3& v : shape.vertices()) {
      write_exact(out, v);
      out << '\n';
    }
    for (int f = 0; f < shape.num_faces(); ++f) {
      auto face = shape.face(f);
      out << face.size();
      for (int i : face) out << ' ' << i;
      out << '\n';
    }
  });
}

}  // namespace ballast::io
