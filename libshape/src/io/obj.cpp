#include "ballast/shape/io/obj.h"

#include <algorithm>
#include <limits>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/text_reader.h"

namespace ballast::io {

namespace {

constexpr std::string_view kIgnored[] = {"vt", "vn", "vp", "g", "o", "s", "usemtl", "mtllib", "l", "p"};

// The vertex part of "i", "i/t", "i/t/n" or "i//n", as a 0-based index. Negative references count back
// from the vertices defined so far; positive ones may point forward, so they are range-checked at the end.
long long vertex_reference(const TextReader& in, size_t token, long long vertices_so_far) {
  std::string_view ref = in[token];
  std::string_view vertex = ref.substr(0, ref.find('/'));
  auto i = parse_integer(vertex);
  if (!i) in.fail("expected a vertex reference like 3, 3/1, 3/1/2 or 3//2, got '" + std::string(ref) + "'");
  if (*i == 0) in.fail("vertex reference 0, expected 1-based or negative indices");
  if (*i < 0) {
    if (-*i > vertices_so_far)
      in.fail("vertex reference " + std::to_string(*i) + " points before the first vertex (" +
              std::to_string(vertices_so_far) + " defined so far)");
    return vertices_so_far + *i;
  }
  return *i - 1;
}

}  // namespace

PolygonMesh read_obj_mesh(const std::string& path, NonFinite non_finite) {
  TextReader in(path, read_input_file(path));
  PolygonMesh mesh;
  std::vector<Vec3>& vertices = mesh.vertices;
  std::vector<std::vector<int>>& faces = mesh.faces;
  std::vector<int> face_lines;
  while (in.next()) {
    const std::string_view keyword = in[0];
    if (keyword == "v") {
      const size_t n = in.size() - 1;
      if (n != 3 && n != 4 && n != 6) in.fail("expected 3 coordinates (then optionally w, or r g b), got " + std::to_string(n));
      vertices.push_back(in.point(1, {}, non_finite == NonFinite::Accept));
    } else if (keyword == "f") {
      if (in.size() < 4) in.fail("a face has " + std::to_string(in.size() - 1) + " vertices, expected at least 3");
      std::vector<int>& face = faces.emplace_back();
      for (size_t k = 1; k < in.size(); ++k) {
        long long i = vertex_reference(in, k, static_cast<long long>(vertices.size()));
        if (i > std::numeric_limits<int>::max()) in.fail("vertex reference " + std::string(in[k]) + " is too large");
        face.push_back(static_cast<int>(i));
      }
      face_lines.push_back(in.line_number());
    } else if (std::ranges::find(kIgnored, keyword) == std::end(kIgnored)) {
      in.fail("unsupported statement '" + std::string(keyword) + "', expected v, f or one of vt vn vp g o s usemtl mtllib l p");
    }
  }
  if (vertices.empty() && faces.empty()) in.fail("no vertices or faces, expected 'v' and 'f' lines");
  for (size_t f = 0; f < faces.size(); ++f)
    for (int i : faces[f])
      if (i >= static_cast<int>(vertices.size()))
        throw error_at(path, face_lines[f], "vertex reference " + std::to_string(i + 1) + " out of range, the file has " +
                                                std::to_string(vertices.size()) + " vertices");
  return mesh;
}

ConvexPolyhedron read_obj(const std::string& path) {
  PolygonMesh mesh = read_obj_mesh(path);
  return with_file_context(path, [&] { return ConvexPolyhedron::from_mesh(std::move(mesh.vertices), mesh.faces); });
}

void write_obj(const ConvexPolyhedron& shape, const std::string& path) {
  if (shape.empty()) throw IoError("cannot write " + path + ": the polyhedron is empty");
  write_file_atomically(path, [&](std::ostream& out) {
    out << "# ballast convex polyhedron, metres: " << shape.num_vertices() << " vertices, " << shape.num_faces()
        << " faces\n";
    for (const Vec3& v : shape.vertices()) {
      out << "v ";
      write_exact(out, v);
      out << '\n';
    }
    for (int f = 0; f < shape.num_faces(); ++f) {
      out << 'f';
      for (int i : shape.face(f)) out << ' ' << i + 1;
      out << '\n';
    }
  });
}

}  // namespace ballast::io
