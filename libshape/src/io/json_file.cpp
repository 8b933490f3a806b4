#include "ballast/shape/io/json_file.h"

#include <algorithm>
#include <vector>

#include "ballast/shape/io/input_file.h"

namespace ballast::io {

using nlohmann::json;

namespace {

// nlohmann's DOM builder, which also tracks where in the document it is (object keys, array indices),
// and keeps the first error with its byte position instead of throwing it.
class LocatingParser : public nlohmann::detail::json_sax_dom_parser<json> {
  using Base = nlohmann::detail::json_sax_dom_parser<json>;

 public:
  explicit LocatingParser(json& root) : Base(root, false) {}

  bool null() { return value() && Base::null(); }
  bool boolean(bool v) { return value() && Base::boolean(v); }
  bool number_integer(number_integer_t v) { return value() && Base::number_integer(v); }
  bool number_unsigned(number_unsigned_t v) { return value() && Base::number_unsigned(v); }
  bool number_float(number_float_t v, const string_t& s) { return value() && Base::number_float(v, s); }
  bool string(string_t& v) { return value() && Base::string(v); }
  bool binary(binary_t& v) { return value() && Base::binary(v); }
  bool start_object(std::size_t n) {
    value();
    frames_.push_back({false, 0, {}});
    return Base::start_object(n);
  }
  bool start_array(std::size_t n) {
    value();
    frames_.push_back({true, 0, {}});
    return Base::start_array(n);
  }
  bool end_object() {
    frames_.pop_back();
    return Base::end_object();
  }
  bool end_array() {
    frames_.pop_back();
    return Base::end_array();
  }
  bool key(string_t& k) {
    frames_.back().key = k;
    return Base::key(k);
  }
  template <class Exception>
  bool parse_error(std::size_t position, const std::string& token, const Exception& e) {
    position_ = position;
    token_ = token;
    id_ = e.id;
    what_ = e.what();
    location_ = location();
    return false;
  }

  std::size_t position() const { return position_; }
  const std::string& token() const { return token_; }
  int id() const { return id_; }
  const std::string& what() const { return what_; }
  const std::string& where() const { return location_; }

 private:
  struct Frame {
    bool array;
    std::size_t next;  // arrays: the index of the next element
    std::string key;   // objects: the key being read
  };

  bool value() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().next;
    return true;
  }

  // "shapes[0].vertices[3][1]": every frame but the innermost has an open element (next - 1); the
  // innermost is where the failing value would have gone (next).
  std::string location() const {
    std::string out;
    for (size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.array) {
        const std::size_t index = i + 1 < frames_.size() ? f.next - 1 : f.next;
        out += "[" + std::to_string(index) + "]";
      } else if (!f.key.empty() || i + 1 < frames_.size()) {
        out += (out.empty() ? "" : ".") + f.key;
      }
    }
    return out;
  }

  std::vector<Frame> frames_;
  std::size_t position_ = 0;
  std::string token_, what_, location_;
  int id_ = 0;
};

// nlohmann's messages start with "[json.exception.parse_error.101] ".
std::string without_prefix(const std::string& what) {
  const size_t end = what.find("] ");
  return what.rfind("[json.exception.", 0) == 0 && end != std::string::npos ? what.substr(end + 2) : what;
}

}  // namespace

json parse_json_text(const std::string& path, const std::string& text) {
  json doc;
  LocatingParser parser(doc);
  if (json::sax_parse(text, &parser)) return doc;
  const std::string at = parser.where().empty() ? "" : " at " + parser.where();
  if (parser.id() == 406) {
    // Number overflow: nlohmann gives no line; the token ends at the reported position.
    const size_t start = std::min(text.size(), parser.position() - std::min(parser.position(), parser.token().size()));
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(start), '\n');
    size_t line_begin = 0;
    if (const size_t newline = start == 0 ? std::string::npos : text.rfind('\n', start - 1);
        newline != std::string::npos)
      line_begin = newline + 1;
    const size_t column = start - line_begin + 1;
    throw IoError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": the number " + parser.token() +
                  at + " is out of range of a double, expected a finite number");
  }
  throw IoError(path + ": not valid JSON: " + without_prefix(parser.what()) +
                (at.empty() ? "" : " (" + at.substr(1) + ")"));
}

json read_json_file(const std::string& path) { return parse_json_text(path, read_input_file(path)); }

}  // namespace ballast::io
