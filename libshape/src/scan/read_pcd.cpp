#include "ballast/shape/scan/read_pcd.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>
#include <string_view>

#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/text_reader.h"

namespace ballast::scan {
namespace {

constexpr int kMaxFields = 4096;  // PCL's widest descriptors have a few hundred values
constexpr int kMaxCountPerField = 65536;
constexpr std::size_t kMaxPointBytes = 1 << 20;

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> tokens;
  constexpr std::string_view kSpace = " \t\r";
  for (size_t i = line.find_first_not_of(kSpace); i != std::string_view::npos; i = line.find_first_not_of(kSpace, i)) {
    size_t j = line.find_first_of(kSpace, i);
    if (j == std::string_view::npos) j = line.size();
    tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

class Lines {
 public:
  Lines(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}
  // The next line's tokens (empty lines skipped by the caller); false at the end.
  bool next(std::string_view& line) {
    if (pos_ >= bytes_.size()) return false;
    size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) end = bytes_.size();
    line = std::string_view(bytes_.data() + pos_, end - pos_);
    pos_ = std::min(bytes_.size(), end + 1);
    ++number_;
    return true;
  }
  size_t pos() const { return pos_; }
  int number() const { return number_; }
  [[noreturn]] void fail(const std::string& what) const { throw io::error_at(path_, number_, what); }

 private:
  const std::string& path_;
  const std::string& bytes_;
  size_t pos_ = 0;
  int number_ = 0;
};

long long integer(const Lines& in, std::string_view token, const std::string& what, long long lo, long long hi) {
  const auto v = io::parse_integer(token);
  if (!v || *v < lo || *v > hi)
    in.fail(what + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" +
            std::string(token) + "'");
  return *v;
}

std::uint32_t get_u32(const std::string& bytes, size_t at) {
  std::uint32_t x = 0;
  for (int i = 3; i >= 0; --i) x = (x << 8) | static_cast<unsigned char>(bytes[at + i]);
  return x;
}

}  // namespace

namespace {

// Walks an LZF stream (the format of PCD's binary_compressed) without unpacking it: every run and back
// reference must fit, so that unpack_lzf below cannot go out of bounds. A control byte
// below 32 starts a literal run of that many plus one bytes; otherwise its top three bits (7: plus the
// next byte) plus two are a copy's length, its low five bits and the next byte its distance minus one.
void check_lzf(const std::string& where, const std::string& bytes, std::uint64_t start, std::uint64_t size,
               std::uint64_t unpacked) {
  const auto* in = reinterpret_cast<const unsigned char*>(bytes.data()) + start;
  std::uint64_t ip = 0, op = 0;
  auto bad = [&](const std::string& what) {
    throw io::IoError(where + ": binary_compressed data is corrupt (" + what + " at byte " + std::to_string(ip) +
                      " of " + std::to_string(size) + ")");
  };
  while (ip < size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::uint64_t len = ctrl + 1;
      if (len > size - ip) bad("a literal run past the end");
      if (len > unpacked - op) bad("more bytes than it unpacks to");
      ip += len;
      op += len;
    } else {
      std::uint64_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= size) bad("a copy length past the end");
        len += in[ip++];
      }
      if (ip >= size) bad("a copy distance past the end");
      const std::uint64_t back = ((ctrl & 0x1fu) << 8) + in[ip++] + 1;
      len += 2;
      if (back > op) bad("a copy from before the start");
      if (len > unpacked - op) bad("more bytes than it unpacks to");
      op += len;
    }
  }
  if (op != unpacked)
    throw io::IoError(where + ": binary_compressed data unpacks to " + std::to_string(op) + " bytes, its size says " +
                      std::to_string(unpacked));
}

}  // namespace

PcdHeader check_pcd(const std::string& path, const std::string& bytes) {
  if (bytes.empty()) throw io::IoError(path + ": empty file, expected a PCD point cloud");
  PcdHeader h;
  Lines in(path, bytes);
  // The keywords in the order PCL writes them; each at most once. `stage` is the index of the last seen.
  static constexpr const char* kOrder[] = {"VERSION", "FIELDS", "SIZE",      "TYPE",   "COUNT",
                                           "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  int stage = -1;
  bool has_points = false, has_width = false, has_size = false, has_type = false;
  std::string_view line;
  while (h.data.empty()) {
    if (!in.next(line)) {
      if (stage < 0) in.fail("no PCD header: expected lines FIELDS, SIZE, TYPE, WIDTH, POINTS and DATA");
      in.fail("unexpected end of the header, expected a DATA line (ascii, binary or binary_compressed)");
    }
    // The header is text: a NUL or another control byte in it is a binary file, not a PCD header.
    for (const char c : line)
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r')
        in.fail("a control byte in the header, expected text lines");
    const auto tokens = split(line);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string_view key = tokens[0];
    const auto* found = std::find_if(std::begin(kOrder), std::end(kOrder), [&](const char* k) { return key == k; });
    if (found == std::end(kOrder))
      in.fail("unexpected '" + std::string(key.substr(0, 40)) +
              "', expected a PCD header line (VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA) or "
              "a '#' comment: not a PCD file?");
    const int index = static_cast<int>(found - std::begin(kOrder));
    if (index <= stage)
      in.fail("'" + std::string(key) +
              "' out of order or repeated, expected the order VERSION FIELDS SIZE TYPE "
              "COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA");
    // FIELDS, then SIZE, then TYPE, before anything that depends on them.
    if (index > 1 && h.fields.empty()) in.fail("'" + std::string(key) + "' before FIELDS");
    if (index > 2 && !has_size) in.fail("'" + std::string(key) + "' before SIZE");
    if (index > 3 && !has_type) in.fail("'" + std::string(key) + "' before TYPE");
    stage = index;
    has_size = has_size || key == "SIZE";
    has_type = has_type || key == "TYPE";
    const size_t n = tokens.size() - 1;
    const std::string name(key);
    auto per_field = [&] {
      if (n != h.fields.size())
        in.fail(name + " has " + std::to_string(n) + " values, expected one per field (" +
                std::to_string(h.fields.size()) + ")");
    };
    if (key == "FIELDS") {
      if (n == 0 || n > static_cast<size_t>(kMaxFields))
        in.fail("FIELDS: expected 1 to " + std::to_string(kMaxFields) + " field names, got " + std::to_string(n));
      for (size_t i = 1; i < tokens.size(); ++i) h.fields.push_back({std::string(tokens[i]), 4, 'F', 1});
    } else if (key == "SIZE") {
      per_field();
      for (size_t i = 0; i < n; ++i) {
        const long long s = integer(in, tokens[i + 1], "SIZE of field '" + h.fields[i].name + "'", 1, 8);
        if (s != 1 && s != 2 && s != 4 && s != 8)
          in.fail("SIZE of field '" + h.fields[i].name + "' is " + std::to_string(s) + ", expected 1, 2, 4 or 8");
        h.fields[i].size = static_cast<int>(s);
      }
    } else if (key == "TYPE") {
      per_field();
      for (size_t i = 0; i < n; ++i) {
        const std::string_view t = tokens[i + 1];
        PcdField& f = h.fields[i];
        const bool ok = t.size() == 1 && ((t[0] == 'F' && (f.size == 4 || f.size == 8)) ||
                                          ((t[0] == 'I' || t[0] == 'U') && f.size != 8));
        if (!ok)
          in.fail("TYPE of field '" + f.name + "' is '" + std::string(t.substr(0, 20)) + "' with SIZE " +
                  std::to_string(f.size) + ", expected F (size 4 or 8), I or U (size 1, 2 or 4)");
        f.type = t[0];
      }
    } else if (key == "COUNT") {
      per_field();
      for (size_t i = 0; i < n; ++i)
        h.fields[i].count = static_cast<int>(
            integer(in, tokens[i + 1], "COUNT of field '" + h.fields[i].name + "'", 1, kMaxCountPerField));
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (n != 1) in.fail(name + ": expected one integer, got " + std::to_string(n) + " values");
      const auto v = static_cast<std::uint64_t>(
          integer(in, tokens[1], name, key == "POINTS" ? 0 : 1, static_cast<long long>(io::kMaxElements)));
      if (key == "WIDTH")
        h.width = v, has_width = true;
      else if (key == "HEIGHT")
        h.height = v;
      else
        h.points = v, has_points = true;
    } else if (key == "VIEWPOINT") {
      if (n != 7) in.fail("VIEWPOINT: expected 7 numbers (tx ty tz qw qx qy qz), got " + std::to_string(n));
      for (size_t i = 1; i < tokens.size(); ++i)
        if (!io::parse_double(tokens[i])) in.fail("VIEWPOINT: expected a number, got '" + std::string(tokens[i]) + "'");
    } else if (key == "DATA") {
      if (n != 1 || (tokens[1] != "ascii" && tokens[1] != "binary" && tokens[1] != "binary_compressed"))
        in.fail("DATA: expected ascii, binary or binary_compressed");
      if (!has_width || !has_points) in.fail("no WIDTH or no POINTS line before DATA (a PCD file needs both)");
      h.data = std::string(tokens[1]);
    }
  }
  const int data_line = in.number();
  h.data_offset = in.pos();

  for (const PcdField& f : h.fields) {
    h.point_bytes += static_cast<size_t>(f.size) * static_cast<size_t>(f.count);
    h.values_per_point += static_cast<size_t>(f.count);
  }
  if (h.point_bytes > kMaxPointBytes)
    throw io::IoError(path + ": " + std::to_string(h.point_bytes) + " bytes per point, expected at most " +
                      std::to_string(kMaxPointBytes));
  for (const char* axis : {"x", "y", "z"}) {
    const auto n = std::count_if(h.fields.begin(), h.fields.end(), [&](const PcdField& f) { return f.name == axis; });
    const auto it = std::find_if(h.fields.begin(), h.fields.end(), [&](const PcdField& f) { return f.name == axis; });
    if (n != 1 || it->type != 'F' || it->size != 4 || it->count != 1)
      throw io::IoError(path + ": field '" + axis + "' " +
                        (n == 0  ? "is missing"
                         : n > 1 ? "appears twice"
                                 : "is not one float32") +
                        ", expected FIELDS x y z ... with SIZE 4, TYPE F, COUNT 1 each");
  }
  const std::uint64_t grid = h.width * h.height;  // both <= 1e8: no overflow
  if (grid != h.points)
    throw io::IoError(path + ": WIDTH x HEIGHT = " + std::to_string(h.width) + " x " + std::to_string(h.height) +
                      " is not POINTS " + std::to_string(h.points));
  if (h.points == 0) throw io::IoError(path + ": POINTS 0, expected a cloud of at least one point");

  const std::uint64_t available = bytes.size() - h.data_offset;
  const std::string where = path + ":" + std::to_string(data_line);
  if (h.data == "binary") {
    io::check_claimed_count(where, h.points, "points of " + std::to_string(h.point_bytes) + " bytes", h.point_bytes,
                            available);
  } else if (h.data == "binary_compressed") {
    if (available < 8)
      throw io::IoError(where + ": binary_compressed data without its two sizes (8 bytes), the file ends after " +
                        std::to_string(available));
    const std::uint64_t compressed = get_u32(bytes, h.data_offset), uncompressed = get_u32(bytes, h.data_offset + 4);
    if (compressed > available - 8)
      throw io::IoError(where + ": binary_compressed data of " + std::to_string(compressed) + " bytes, only " +
                        std::to_string(available - 8) + " follow (truncated)");
    if (uncompressed != h.points * h.point_bytes)
      throw io::IoError(where + ": binary_compressed data unpacks to " + std::to_string(uncompressed) +
                        " bytes, the header needs POINTS x point size = " + std::to_string(h.points * h.point_bytes));
    // LZF expands at most about 100 times (a 3-byte back reference copies up to 264 bytes).
    if (uncompressed > 100 * compressed + 1024)
      throw io::IoError(where + ": binary_compressed data of " + std::to_string(compressed) +
                        " bytes cannot unpack to " + std::to_string(uncompressed) + " (corrupt sizes)");
    check_lzf(where, bytes, h.data_offset + 8, compressed, uncompressed);
  } else {
    // Empty lines are skipped (as PCL does) and every other line is one point, so each of the first
    // POINTS non-empty lines must hold exactly the header's number of values.
    std::uint64_t seen = 0;
    while (seen < h.points) {
      if (!in.next(line))
        in.fail("unexpected end of file after " + std::to_string(seen) + " of the " + std::to_string(h.points) +
                " points the header announces");
      if (line.empty()) continue;
      const auto tokens = split(line);
      if (tokens.size() != h.values_per_point)
        in.fail("point " + std::to_string(seen) + " has " + std::to_string(tokens.size()) + " values, expected " +
                std::to_string(h.values_per_point) + " (one per field and count)");
      for (const std::string_view t : tokens)
        if (!io::parse_double(t))
          in.fail("point " + std::to_string(seen) + ": expected a number, got '" + std::string(t.substr(0, 40)) + "'");
      ++seen;
    }
  }
  return h;
}

namespace {

// Unpacks an LZF stream that check_lzf accepted into exactly `unpacked` bytes.
std::string unpack_lzf(const std::string& bytes, std::uint64_t start, std::uint64_t size, std::uint64_t unpacked) {
  const auto* in = reinterpret_cast<const unsigned char*>(bytes.data()) + start;
  std::string out(unpacked, '\0');
  std::uint64_t ip = 0, op = 0;
  while (ip < size) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::uint64_t len = ctrl + 1;
      std::memcpy(out.data() + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      std::uint64_t len = ctrl >> 5;
      if (len == 7) len += in[ip++];
      const std::uint64_t back = ((ctrl & 0x1fu) << 8) + in[ip++] + 1;
      len += 2;
      for (std::uint64_t i = 0; i < len; ++i, ++op) out[op] = out[op - back];  // may overlap: byte by byte
    }
  }
  return out;
}

float float_at(const char* p) {
  float x;
  std::memcpy(&x, p, sizeof x);  // PCD's binary data is little-endian, as this machine
  return x;
}

}  // namespace

TriangleMesh read_pcd_bytes(const std::string& path, const std::string& bytes, std::vector<std::string>& warnings) {
  const PcdHeader h = check_pcd(path, bytes);
  // Where x, y and z sit: their byte offsets in a point (binary), their offsets in a field-by-field
  // layout (binary_compressed stores each field's values for all points together), their token index
  // (ascii).
  std::size_t byte_offset[3] = {}, column_offset[3] = {}, token[3] = {};
  {
    std::size_t bytes_before = 0, values_before = 0;
    for (const PcdField& f : h.fields) {
      const int axis = f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1;
      if (axis >= 0) {
        byte_offset[axis] = bytes_before;
        column_offset[axis] = bytes_before * h.points;
        token[axis] = values_before;
      }
      bytes_before += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);
      values_before += static_cast<std::size_t>(f.count);
    }
  }
  TriangleMesh mesh;
  mesh.vertices.reserve(h.points);
  std::uint64_t bad = 0;
  auto add = [&](float x, float y, float z) {
    const Vec3 v(x, y, z);
    if (v.allFinite()) mesh.vertices.push_back(v);
    else ++bad;
  };
  if (h.data == "binary") {
    const char* data = bytes.data() + h.data_offset;
    for (std::uint64_t i = 0; i < h.points; ++i) {
      const char* point = data + i * h.point_bytes;
      add(float_at(point + byte_offset[0]), float_at(point + byte_offset[1]), float_at(point + byte_offset[2]));
    }
  } else if (h.data == "binary_compressed") {
    const std::string data =
        unpack_lzf(bytes, h.data_offset + 8, get_u32(bytes, h.data_offset), h.points * h.point_bytes);
    for (std::uint64_t i = 0; i < h.points; ++i)
      add(float_at(data.data() + column_offset[0] + 4 * i), float_at(data.data() + column_offset[1] + 4 * i),
          float_at(data.data() + column_offset[2] + 4 * i));
  } else {
    // check_pcd has seen that each of the first POINTS non-empty lines holds the right number of numbers.
    std::size_t pos = h.data_offset;
    std::vector<std::string_view> tokens;
    for (std::uint64_t seen = 0; seen < h.points;) {
      std::size_t end = bytes.find('\n', pos);
      if (end == std::string::npos) end = bytes.size();
      const std::string_view line(bytes.data() + pos, end - pos);
      pos = end + 1;
      if (line.empty()) continue;
      tokens = split(line);
      float xyz[3];
      for (int a = 0; a < 3; ++a) {
        std::string_view t = tokens[token[a]];
        if (!t.empty() && t[0] == '+') t.remove_prefix(1);
        // float directly, correctly rounded (as PCL's stream extraction); the check accepted it as a number
        const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), xyz[a]);
        if (ec == std::errc::result_out_of_range) xyz[a] = static_cast<float>(*io::parse_double(t));  // inf or 0
        else if (ec != std::errc()) xyz[a] = std::numeric_limits<float>::quiet_NaN();
      }
      add(xyz[0], xyz[1], xyz[2]);
      ++seen;
    }
  }
  if (bad) warnings.push_back(std::to_string(bad) + " points with NaN or infinite coordinates skipped");
  if (mesh.vertices.empty()) throw io::IoError(path + ": no finite points in the PCD file");
  return mesh;
}

TriangleMesh read_pcd(const std::string& path, std::vector<std::string>& warnings) {
  return read_pcd_bytes(path, io::read_input_file(path), warnings);
}

}  // namespace ballast::scan
