#pragma once
// Reads a JSON document into plain structs with errors that name the file and JSON pointer.
// Include only from the .cpp files that turn JSON into structs (design_json, presets, sweep,
// manifest); it declares nlohmann::json without defining it (json_fwd.hpp), so those files
// include <nlohmann/json.hpp> themselves and no other header carries it.

#include "core/error.hpp"
#include "core/geometry.hpp"

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace pdw {

/// Parses JSON text; on a syntax error throws InputError with "line:column".
nlohmann::json parse_json_text(const std::string& text, const std::string& file);

/// A view of one JSON object that records which keys were read, so finish() can report unknown
/// keys with the nearest valid key.
class JsonObject {
  public:
    JsonObject(const nlohmann::json& j, std::string file, std::string pointer);

    /// Whether the key is present; also records it as a known key for finish().
    bool has(const std::string& key);
    const nlohmann::json& raw(const std::string& key);
    std::string pointer(const std::string& key) const { return m_pointer + "/" + key; }
    const std::string& pointer() const { return m_pointer; }
    const std::string& file() const { return m_file; }

    [[noreturn]] void fail(const std::string& key, const std::string& what) const;

    double number(const std::string& key);
    double number(const std::string& key, double fallback);
    double positive(const std::string& key);
    double positive(const std::string& key, double fallback);
    double non_negative(const std::string& key, double fallback);
    /// A number within [lo, hi].
    double in_range(const std::string& key, double fallback, double lo, double hi);
    int integer(const std::string& key, int lo, int hi);
    int integer(const std::string& key, int fallback, int lo, int hi);
    bool boolean(const std::string& key, bool fallback);
    std::string string(const std::string& key);
    std::string string(const std::string& key, const std::string& fallback);
    std::string one_of(const std::string& key, const std::vector<std::string>& allowed,
                       const std::string& fallback);
    Vec2 vec2(const std::string& key);
    std::optional<Vec2> opt_vec2(const std::string& key);
    JsonObject object(const std::string& key);
    const nlohmann::json& array(const std::string& key);

    /// Throws on the first key that was never read, suggesting the nearest allowed key.
    void finish(const std::vector<std::string>& also_allowed = {}) const;

  private:
    const nlohmann::json& m_json;
    std::string m_file;
    std::string m_pointer;
    std::set<std::string> m_known;
};

/// Checks a JSON value is a finite number; throws naming `pointer`.
double json_number(const nlohmann::json& v, const std::string& file, const std::string& pointer);
Vec2 json_vec2(const nlohmann::json& v, const std::string& file, const std::string& pointer);
std::string json_type_name(const nlohmann::json& v);

} // namespace pdw
