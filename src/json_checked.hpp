// JSON input that rejects what nlohmann accepts silently: a key that appears twice in one object
// (nlohmann keeps the last), nesting deeper than kMaxJsonDepth, and a NUL byte (nlohmann's lexer
// takes it for the end of the input, so "{} NUL garbage" would parse). Used by every reader of
// user-written JSON (scenes, materials imports, simulate --compare-with). json_excerpt() is the
// one way an error message shows a JSON value: short, and never recursing into a deep value.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "grainscale/error.hpp"
#include "grainscale/input_file.hpp"

namespace grainscale::detail {

/// A key escaped for a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
inline std::string json_pointer_escape(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

/// At most `max_chars` characters of `value` as JSON ("..." marks a cut). Visits only as much of
/// the value as it prints, so its recursion depth is bounded by `max_chars` however deep the value.
inline void json_excerpt_into(const nlohmann::json& value, std::size_t max_chars, std::string& out) {
  if (out.size() >= max_chars) return;
  if (value.is_array() || value.is_object()) {
    out += value.is_array() ? '[' : '{';
    bool first = true;
    for (auto it = value.begin(); it != value.end() && out.size() < max_chars; ++it) {
      if (!first) out += ',';
      first = false;
      if (value.is_object()) out += nlohmann::json(it.key()).dump() + ':';
      json_excerpt_into(*it, max_chars, out);
    }
    out += value.is_array() ? ']' : '}';
  } else if (value.is_string() && value.get_ref<const std::string&>().size() > max_chars) {
    out += nlohmann::json(value.get_ref<const std::string&>().substr(0, max_chars)).dump();
  } else {
    out += value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
}

inline std::string json_excerpt(const nlohmann::json& value, std::size_t max_chars = 60) {
  std::string out;
  json_excerpt_into(value, max_chars, out);
  if (out.size() > max_chars) out = out.substr(0, max_chars - 3) + "...";
  return out;
}

/// Parser callback: throws InputError "POINTER: duplicate key "K" (every key may appear once)",
/// and "POINTER...: nested deeper than kMaxJsonDepth levels" before the parser goes deeper.
class DuplicateKeyCheck {
 public:
  bool operator()(int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start:
      case E::array_start:
        if (depth >= static_cast<int>(kMaxJsonDepth) || frames_.size() >= kMaxJsonDepth) too_deep();
        frames_.push_back({event == E::array_start, 0, "", {}});
        break;
      case E::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second) {
          throw InputError(pointer() + ": duplicate key \"" + f.key + "\" (every key may appear once)");
        }
        break;
      }
      case E::object_end:
      case E::array_end:
        frames_.pop_back();
        advance();
        break;
      case E::value: advance(); break;
    }
    return true;
  }

 private:
  struct Frame {
    bool array;
    std::size_t index;
    std::string key;
    std::set<std::string> keys;
  };
  [[noreturn]] void too_deep() const {
    std::string p = pointer();
    if (p.size() > 40) p = p.substr(0, 40) + "...";
    throw InputError(p + ": nested deeper than " + std::to_string(kMaxJsonDepth) +
                     " arrays and objects (the limit for JSON input)");
  }
  void advance() {
    if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
  }
  std::string pointer() const {
    std::string p;
    for (const Frame& f : frames_) p += f.array ? "/" + std::to_string(f.index) : "/" + json_pointer_escape(f.key);
    return p;
  }
  std::vector<Frame> frames_;
};

/// nlohmann::json::parse with duplicate keys, nesting deeper than kMaxJsonDepth and NUL bytes
/// rejected (InputError naming the pointer or the byte offset); nlohmann's own parse_error /
/// out_of_range propagate for the caller to word.
inline nlohmann::json parse_json_checked(const std::string& text) {
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    throw InputError("byte " + std::to_string(nul) +
                     ": a NUL byte; JSON text cannot contain one (is this a JSON file?)");
  }
  return nlohmann::json::parse(text, DuplicateKeyCheck{});
}

}  // namespace grainscale::detail
