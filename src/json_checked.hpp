// JSON input that rejects what nlohmann accepts silently: a key that appears twice in one object
// (nlohmann keeps the last). Used by every reader of user-written JSON (scenes, materials imports).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "grainscale/error.hpp"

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

/// Parser callback: throws InputError "POINTER: duplicate key "K" (every key may appear once)".
class DuplicateKeyCheck {
 public:
  bool operator()(int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using E = nlohmann::json::parse_event_t;
    switch (event) {
      case E::object_start: frames_.push_back({false, 0, "", {}}); break;
      case E::array_start: frames_.push_back({true, 0, "", {}}); break;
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

/// nlohmann::json::parse with duplicate keys rejected (InputError naming the pointer); nlohmann's
/// own parse_error / out_of_range propagate for the caller to word.
inline nlohmann::json parse_json_checked(const std::string& text) { return nlohmann::json::parse(text, DuplicateKeyCheck{}); }

}  // namespace grainscale::detail
