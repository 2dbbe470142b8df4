// grainscale/terminal_text.hpp — text from files and databases made safe for a terminal.
//
// Names, notes, sources and scene descriptions come from users and other tools; printed raw, an
// ESC sequence could recolour, move the cursor or retitle the terminal, a NUL or CR hide text.
// Every text renderer (plan, match, scale, materials list/show, Markdown) passes such text
// through escape_control_characters; JSON output escapes control characters itself; HTML and
// SVG pass it through escape_control_characters before XML-escaping (XML 1.0 forbids most C0
// characters even as references).
#pragma once

#include <string>
#include <string_view>

namespace grainscale {

/// `text` with every control character written as an escape, everything else unchanged:
///   - C0 controls (U+0000-U+001F) except line feed and tab, and DEL (U+007F): `\xHH`
///     (ESC is `\x1b`, NUL `\x00`, CR `\x0d`);
///   - C1 controls (U+0080-U+009F, two bytes in UTF-8): `\u0080` ... `\u009f`;
///   - a byte that is not part of valid UTF-8 (a raw 0x9b would be CSI on an 8-bit terminal): `\xHH`;
///   - the Unicode bidirectional embeddings, overrides and isolates (U+202A-U+202E,
///     U+2066-U+2069): `\u202e` etc. They are valid text, but a right-to-left override in a
///     material name reorders what follows it on screen, so "steel" could display as another name.
/// Valid UTF-8 outside those ranges ("Pöschel", "Saluëña", "µm") is kept byte for byte; a backslash
/// is not escaped (so the output of ordinary text never changes).
std::string escape_control_characters(std::string_view text);

/// Length (1 to 4) of the well-formed UTF-8 sequence that starts at byte i of `text` (RFC 3629:
/// no overlong forms, no surrogates, at most U+10FFFF), or 0 when the bytes there are not one.
std::size_t utf8_sequence_length(std::string_view text, std::size_t i);

}  // namespace grainscale
