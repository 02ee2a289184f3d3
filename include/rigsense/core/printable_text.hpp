#pragma once
// Text that is safe to show and to hand to Python: error messages quote what they found in a
// file (a CSV cell, the JSON parser's "last read"), and a corrupted file puts any byte there. A
// message that is not valid UTF-8 cannot become a Python str: pybind11 then raised the error with
// its message lost, and str(issue) failed with a UnicodeDecodeError.
#include <string>
#include <string_view>

namespace rigsense {

/// `text` with valid UTF-8 kept as it is, tab and newline kept, and every other byte (invalid
/// UTF-8, control characters, DEL) written as \xNN.
inline std::string printable_text(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  const auto escape = [&](unsigned char byte) {
    out += "\\x";
    out += kHex[byte >> 4];
    out += kHex[byte & 15];
  };
  for (std::size_t i = 0; i < text.size();) {
    const auto byte = static_cast<unsigned char>(text[i]);
    if (byte < 0x80) {
      if ((byte < 0x20 && byte != '\t' && byte != '\n') || byte == 0x7f) {
        escape(byte);
      } else {
        out += char(byte);
      }
      ++i;
      continue;
    }
    // The length a lead byte announces, and the range its first continuation byte must lie in
    // (RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF).
    std::size_t length = 0;
    unsigned char low = 0x80, high = 0xbf;
    if (byte >= 0xc2 && byte <= 0xdf) {
      length = 2;
    } else if (byte >= 0xe0 && byte <= 0xef) {
      length = 3;
      if (byte == 0xe0) low = 0xa0;
      if (byte == 0xed) high = 0x9f;
    } else if (byte >= 0xf0 && byte <= 0xf4) {
      length = 4;
      if (byte == 0xf0) low = 0x90;
      if (byte == 0xf4) high = 0x8f;
    }
    bool valid = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; valid && k < length; ++k) {
      const auto next = static_cast<unsigned char>(text[i + k]);
      valid = k == 1 ? (next >= low && next <= high) : (next >= 0x80 && next <= 0xbf);
    }
    if (valid) {
      out.append(text.substr(i, length));
      i += length;
    } else {
      escape(byte);
      ++i;
    }
  }
  return out;
}

}  // namespace rigsense
