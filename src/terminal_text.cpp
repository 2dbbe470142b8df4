#include "grainscale/terminal_text.hpp"

#include <cstdio>

namespace grainscale {
namespace {

void append_hex(std::string& out, const char* prefix, unsigned value) {
  char buf[12];
  std::snprintf(buf, sizeof buf, "%s%02x", prefix, value);
  out += buf;
}

// U+202A-U+202E (E2 80 AA-AE) and U+2066-U+2069 (E2 81 A6-A9), at byte i of a 3-byte sequence.
bool is_bidi_control(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[i + k]); };
  if (byte(0) != 0xE2) return false;
  return (byte(1) == 0x80 && byte(2) >= 0xAA && byte(2) <= 0xAE) ||
         (byte(1) == 0x81 && byte(2) >= 0xA6 && byte(2) <= 0xA9);
}

}  // namespace

std::size_t utf8_sequence_length(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned c = byte(i);
  std::size_t len = 0;
  unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF) len = 2;
  else if (c == 0xE0) {
    len = 3;
    lo = 0xA0;
  } else if (c == 0xED) {
    len = 3;
    hi = 0x9F;
  } else if (c >= 0xE1 && c <= 0xEF) len = 3;
  else if (c == 0xF0) {
    len = 4;
    lo = 0x90;
  } else if (c >= 0xF1 && c <= 0xF3) len = 4;
  else if (c == 0xF4) {
    len = 4;
    hi = 0x8F;
  } else return 0;
  if (i + len > text.size() || byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < len; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return len;
}

std::string escape_control_characters(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned c = static_cast<unsigned char>(text[i]);
    const std::size_t len = utf8_sequence_length(text, i);
    if (len == 0) {
      append_hex(out, "\\x", c);
      ++i;
    } else if (len == 1 && ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F)) {
      append_hex(out, "\\x", c);
      ++i;
    } else if (len == 2 && c == 0xC2 && static_cast<unsigned char>(text[i + 1]) <= 0x9F) {
      append_hex(out, "\\u00", static_cast<unsigned char>(text[i + 1]));  // U+0080..U+009F
      i += 2;
    } else if (len == 3 && is_bidi_control(text, i)) {
      append_hex(out, "\\u20",
                 ((static_cast<unsigned char>(text[i + 1]) & 0x03u) << 6) |
                     (static_cast<unsigned char>(text[i + 2]) & 0x3Fu));
      i += 3;
    } else {
      out.append(text, i, len);
      i += len;
    }
  }
  return out;
}

}  // namespace grainscale
