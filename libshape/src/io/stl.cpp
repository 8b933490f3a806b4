#include "ballast/shape/io/stl.h"

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/text_reader.h"

namespace ballast::io {

namespace {

constexpr size_t kHeaderBytes = 80;
constexpr size_t kPreambleBytes = kHeaderBytes + 4;  // header + uint32 triangle count
constexpr size_t kTriangleBytes = 50;                // normal, 3 vertices (12 float32), uint16 attribute
// Deliberately not starting with "solid", so no reader mistakes the file for ascii.
constexpr char kBinaryHeader[] = "binary STL by ballast: float32 metres, rounded from double (lossy)";
static_assert(sizeof kBinaryHeader <= kHeaderBytes);

// Binary STL is little-endian whatever the host; assemble the bytes explicitly.
uint32_t get_u32(const char* p) {
  uint32_t x = 0;
  for (int i = 3; i >= 0; --i) x = (x << 8) | static_cast<unsigned char>(p[i]);
  return x;
}
void put_u32(std::ostream& out, uint32_t x) {
  char b[4];
  for (char& c : b) c = static_cast<char>(x & 0xffu), x >>= 8;
  out.write(b, 4);
}
void put_f32(std::ostream& out, float x) { put_u32(out, std::bit_cast<uint32_t>(x)); }

bool looks_like_ascii(const std::string& bytes) {
  size_t start = bytes.find_first_not_of(" \t\r\n");
  return start != std::string::npos && bytes.compare(start, 5, "solid") == 0 && bytes.find("facet") != std::string::npos;
}

using Triangle = StlTriangle;

std::vector<Triangle> parse_binary(const std::string& path, const std::string& bytes, uint32_t count) {
  std::vector<Triangle> triangles(count);
  for (uint32_t t = 0; t < count; ++t) {
    const char* p = bytes.data() + kPreambleBytes + size_t{t} * kTriangleBytes + 12;  // skip the normal
    for (int v = 0; v < 3; ++v)
      for (int c = 0; c < 3; ++c) triangles[t][v][c] = std::bit_cast<float>(get_u32(p + 12 * v + 4 * c));
    for (const Vec3& x : triangles[t])
      if (const std::string problem = coordinate_problem(x.x(), x.y(), x.z()); !problem.empty())
        throw IoError(path + ": triangle " + std::to_string(t) + ": " + problem);
  }
  return triangles;
}

}  // namespace

std::vector<Triangle> parse_ascii_stl(const std::string& path, std::string bytes, NonFinite non_finite) {
  TextReader in(path, std::move(bytes), '\0');
  std::vector<Triangle> triangles;
  bool in_solid = false, in_facet = false, in_loop = false;
  int corners = 0;
  while (in.next()) {
    const std::string_view keyword = in[0];
    if (keyword == "solid" && !in_solid) {
      in_solid = true;  // several solids in one file are read as one
    } else if (keyword == "facet" && in_solid && !in_facet) {
      if (in.size() != 5 || in[1] != "normal") in.fail("expected 'facet normal nx ny nz'");
      in_facet = true;
      corners = 0;
      triangles.emplace_back();
    } else if (keyword == "outer" && in_facet && !in_loop) {
      if (in.size() != 2 || in[1] != "loop") in.fail("expected 'outer loop'");
      in_loop = true;
    } else if (keyword == "vertex" && in_loop) {
      if (corners == 3) in.fail("a fourth vertex in a facet, expected 'endloop' after 3");
      in.expect_count(1, 3, "coordinates");
      triangles.back()[corners++] =
          in.point(1, "triangle " + std::to_string(triangles.size() - 1) + ": ", non_finite == NonFinite::Accept);
    } else if (keyword == "endloop" && in_loop) {
      if (corners != 3) in.fail("a facet with " + std::to_string(corners) + " vertices, expected 3");
      in_loop = false;
    } else if (keyword == "endfacet" && in_facet && !in_loop) {
      in_facet = false;
    } else if (keyword == "endsolid" && in_solid && !in_facet) {
      in_solid = false;
    } else {
      const char* expected = !in_solid ? "'solid'"
                             : in_loop ? "'vertex' or 'endloop'"
                             : in_facet ? "'outer loop' or 'endfacet'"
                                        : "'facet' or 'endsolid'";
      in.fail("unexpected '" + std::string(keyword) + "', expected " + expected);
    }
  }
  if (in_solid) in.fail(std::string("unexpected end of file, expected ") + (in_facet ? "the rest of the facet" : "'endsolid'"));
  return triangles;
}

namespace {

std::vector<Vec3> weld(const std::vector<Triangle>& triangles) {
  std::map<std::array<double, 3>, int> seen;
  std::vector<Vec3> vertices;
  for (const Triangle& t : triangles)
    for (const Vec3& v : t)
      if (seen.emplace(std::array<double, 3>{v.x(), v.y(), v.z()}, static_cast<int>(vertices.size())).second)
        vertices.push_back(v);
  return vertices;
}

template <class Emit>
void for_each_fan_triangle(const ConvexPolyhedron& shape, Emit&& emit) {
  for (int f = 0; f < shape.num_faces(); ++f) {
    auto face = shape.face(f);
    for (size_t k = 1; k + 1 < face.size(); ++k) emit(shape.planes()[f].n, face[0], face[k], face[k + 1]);
  }
}

void write_ascii(const ConvexPolyhedron& shape, std::ostream& out) {
  out << "solid ballast\n";
  for_each_fan_triangle(shape, [&](const Vec3& n, int a, int b, int c) {
    out << "  facet normal ";
    write_exact(out, n);
    out << "\n    outer loop\n";
    for (int i : {a, b, c}) {
      out << "      vertex ";
      write_exact(out, shape.vertices()[i]);
      out << '\n';
    }
    out << "    endloop\n  endfacet\n";
  });
  out << "endsolid ballast\n";
}

void write_binary(const ConvexPolyhedron& shape, const std::string& path, std::ostream& out) {
  char header[kHeaderBytes] = {};
  std::memcpy(header, kBinaryHeader, sizeof kBinaryHeader - 1);
  out.write(header, kHeaderBytes);
  uint32_t count = 0;
  for_each_fan_triangle(shape, [&](const Vec3&, int, int, int) { ++count; });
  put_u32(out, count);
  auto put_vec3 = [&](const Vec3& v) {
    for (int c = 0; c < 3; ++c) {
      const float x = static_cast<float>(v[c]);
      if (!std::isfinite(x)) throw IoError("cannot write " + path + ": a coordinate exceeds the float32 range of binary STL");
      put_f32(out, x);
    }
  };
  for_each_fan_triangle(shape, [&](const Vec3& n, int a, int b, int c) {
    put_vec3(n);
    for (int i : {a, b, c}) put_vec3(shape.vertices()[i]);
    const char attribute[2] = {0, 0};
    out.write(attribute, 2);
  });
}

}  // namespace

ConvexPolyhedron read_stl(const std::string& path) {
  std::string bytes = read_input_file(path);
  if (bytes.empty()) throw IoError(path + ": empty file, expected an ascii or binary STL");
  std::vector<Triangle> triangles;
  if (bytes.size() >= kPreambleBytes &&
      bytes.size() == kPreambleBytes + uint64_t{get_u32(bytes.data() + kHeaderBytes)} * kTriangleBytes) {
    triangles = parse_binary(path, bytes, get_u32(bytes.data() + kHeaderBytes));
  } else if (looks_like_ascii(bytes)) {
    triangles = parse_ascii_stl(path, std::move(bytes));
  } else if (bytes.size() < kPreambleBytes) {
    throw IoError(path + ": " + std::to_string(bytes.size()) +
                  " bytes, too short for a binary STL (84-byte preamble) and not an ascii STL ('solid' ... 'facet')");
  } else {
    const uint64_t count = get_u32(bytes.data() + kHeaderBytes);
    throw IoError(path + ": binary STL header says " + std::to_string(count) + " triangles, which needs 84 + 50*" +
                  std::to_string(count) + " = " + std::to_string(kPreambleBytes + count * kTriangleBytes) +
                  " bytes, but the file has " + std::to_string(bytes.size()) + " (truncated or not an STL)");
  }
  if (triangles.empty()) throw IoError(path + ": no triangles, expected a closed surface");
  return with_file_context(path, [&] { return ConvexPolyhedron::from_points(weld(triangles)); });
}

void write_stl(const ConvexPolyhedron& shape, const std::string& path, StlFormat format) {
  if (shape.empty()) throw IoError("cannot write " + path + ": the polyhedron is empty");
  write_file_atomically(path, [&](std::ostream& out) {
    if (format == StlFormat::Ascii) write_ascii(shape, out);
    else write_binary(shape, path, out);
  });
}

}  // namespace ballast::io
