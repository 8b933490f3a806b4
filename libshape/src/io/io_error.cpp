#include "ballast/shape/io/io_error.h"

namespace ballast::io {

namespace {

std::string printable_whole(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto escape = [&](unsigned char c) {
    static const char* kHex = "0123456789abcdef";
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 15];
  };
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f)
        escape(c);
      else
        out += static_cast<char>(c);
      ++i;
      continue;
    }
    // A well-formed UTF-8 sequence (no overlong forms, no surrogates) is kept: file names may be accented.
    const int length = c >= 0xc2 && c <= 0xdf ? 2 : c >= 0xe0 && c <= 0xef ? 3 : c >= 0xf0 && c <= 0xf4 ? 4 : 0;
    bool ok = length > 0 && i + length <= text.size();
    for (int k = 1; ok && k < length; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
    if (ok && length >= 3) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(c == 0xe0 && c1 < 0xa0) && !(c == 0xed && c1 >= 0xa0) && !(c == 0xf0 && c1 < 0x90) &&
           !(c == 0xf4 && c1 >= 0x90);
    }
    if (!ok) {
      escape(c);
      ++i;
      continue;
    }
    out.append(text.substr(i, static_cast<size_t>(length)));
    i += static_cast<size_t>(length);
  }
  return out;
}

}  // namespace

std::string printable(std::string_view text) {
  // A token quoted from a damaged file can be megabytes long (a 20 MB line of digits): the message
  // keeps its beginning (the file, the line, what was expected) and its end, and says how much is left out.
  constexpr size_t kHead = 600, kTail = 200;
  if (text.size() <= kHead + kTail + 100) return printable_whole(text);
  return printable_whole(text.substr(0, kHead)) + " [... " + std::to_string(text.size() - kHead - kTail) + " bytes left out ...] " +
         printable_whole(text.substr(text.size() - kTail));
}

}  // namespace ballast::io
