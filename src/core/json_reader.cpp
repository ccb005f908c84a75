#include "core/json_reader.hpp"

#include "core/text.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

namespace pdw {

using nlohmann::json;

namespace {

// JSON pointer escaping of one key ("~" -> "~0", "/" -> "~1").
std::string pointer_token(const std::string& key) {
    std::string out;
    for (char c : key)
        out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
    return out;
}

// Follows the parse to know each value's JSON pointer, and refuses a key given twice in one
// object (nlohmann keeps the last silently).
class DuplicateKeyCheck {
  public:
    explicit DuplicateKeyCheck(const std::string& file) : m_file(file) {}
    bool operator()(int depth, json::parse_event_t event, json& parsed) {
        (void)depth;
        switch (event) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
            enter_value();
            m_frames.push_back({event == json::parse_event_t::array_start, -1, {}, {}});
            break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            m_frames.pop_back();
            break;
        case json::parse_event_t::key: {
            Frame& f = m_frames.back();
            std::string key = parsed.get<std::string>();
            if (!f.keys.insert(key).second)
                throw InputError(m_file, pointer() + "/" + pointer_token(key),
                                 "duplicate key \"" + key +
                                     "\" (given twice in this object; only one may stay)");
            f.key = key;
            break;
        }
        case json::parse_event_t::value:
            enter_value();
            break;
        }
        return true;
    }

  private:
    struct Frame {
        bool array = false;
        long index = -1;
        std::set<std::string> keys;
        std::string key;
    };
    void enter_value() {
        if (!m_frames.empty() && m_frames.back().array)
            ++m_frames.back().index;
    }
    std::string pointer() const {
        std::string p;
        for (std::size_t i = 0; i + 1 < m_frames.size(); ++i) {
            const Frame& f = m_frames[i];
            p += "/" + (f.array ? std::to_string(f.index) : pointer_token(f.key));
        }
        return p;
    }
    const std::string& m_file;
    std::vector<Frame> m_frames;
};

} // namespace

json parse_json_text(const std::string& text, const std::string& file) {
    try {
        DuplicateKeyCheck check(file);
        return json::parse(text, [&check](int depth, json::parse_event_t event, json& parsed) {
            return check(depth, event, parsed);
        });
    } catch (const json::parse_error& e) {
        // Turn the byte offset into line:column.
        std::size_t offset = std::min<std::size_t>(e.byte, text.size());
        std::size_t line = 1, col = 1;
        for (std::size_t i = 0; i + 1 < offset; ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        std::string what = e.what();
        // nlohmann's message: "[json.exception.parse_error.101] parse error at line 1, column
        // 2: syntax error while parsing value - invalid literal; last read: 'x'"
        auto pos = what.find(": ", what.find("parse error"));
        std::string detail = pos == std::string::npos ? what : what.substr(pos + 2);
        throw InputError(file, std::to_string(line) + ":" + std::to_string(col),
                         "invalid JSON: " + detail);
    } catch (const json::exception& e) {
        // e.g. out_of_range.406 "number overflow parsing '1e400'"
        std::string what = e.what();
        auto pos = what.find("] ");
        throw InputError(
            file, "", "invalid JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
    }
}

std::string json_type_name(const json& v) {
    if (v.is_null())
        return "null";
    if (v.is_boolean())
        return "a boolean";
    if (v.is_number())
        return "a number";
    if (v.is_string())
        return "a string";
    if (v.is_array())
        return "an array";
    return "an object";
}

double json_number(const json& v, const std::string& file, const std::string& pointer) {
    if (!v.is_number())
        throw InputError(file, pointer, "expected a number, got " + json_type_name(v));
    double d = v.get<double>();
    if (!std::isfinite(d))
        throw InputError(file, pointer, "expected a finite number");
    return d;
}

Vec2 json_vec2(const json& v, const std::string& file, const std::string& pointer) {
    if (!v.is_array() || v.size() != 2)
        throw InputError(file, pointer,
                         "expected [x, y] (an array of two numbers), got " +
                             (v.is_array() ? "an array of " + std::to_string(v.size()) + " elements"
                                           : json_type_name(v)));
    return {json_number(v[0], file, pointer + "/0"), json_number(v[1], file, pointer + "/1")};
}

JsonObject::JsonObject(const json& j, std::string file, std::string pointer)
    : m_json(j), m_file(std::move(file)), m_pointer(std::move(pointer)) {
    if (!m_json.is_object())
        throw InputError(m_file, m_pointer.empty() ? "/" : m_pointer,
                         "expected an object, got " + json_type_name(m_json));
}

bool JsonObject::has(const std::string& key) {
    m_known.insert(key);
    return m_json.contains(key);
}

const json& JsonObject::raw(const std::string& key) {
    m_known.insert(key);
    auto it = m_json.find(key);
    if (it == m_json.end()) {
        // A misspelt key is the likely cause: name it.
        std::string hint;
        for (auto k = m_json.begin(); k != m_json.end(); ++k)
            if (!m_known.count(k.key()) && nearest_word(k.key(), {key}) == key)
                hint = " (found unknown key \"" + k.key() + "\": did you mean \"" + key + "\"?)";
        throw InputError(m_file, m_pointer.empty() ? "/" : m_pointer,
                         "missing required key \"" + key + "\"" + hint);
    }
    return *it;
}

void JsonObject::fail(const std::string& key, const std::string& what) const {
    throw InputError(m_file, pointer(key), what);
}

double JsonObject::number(const std::string& key) {
    return json_number(raw(key), m_file, pointer(key));
}
double JsonObject::number(const std::string& key, double fallback) {
    return has(key) ? number(key) : fallback;
}
double JsonObject::positive(const std::string& key) {
    double v = number(key);
    if (!(v > 0))
        fail(key, "must be positive, got " + format_fixed(v, 6));
    return v;
}
double JsonObject::positive(const std::string& key, double fallback) {
    return has(key) ? positive(key) : fallback;
}
double JsonObject::non_negative(const std::string& key, double fallback) {
    if (!has(key))
        return fallback;
    double v = number(key);
    if (v < 0)
        fail(key, "must not be negative, got " + format_fixed(v, 6));
    return v;
}
double JsonObject::in_range(const std::string& key, double fallback, double lo, double hi) {
    if (!has(key))
        return fallback;
    double v = number(key);
    if (v < lo || v > hi)
        fail(key, "must be between " + format_fixed(lo, 6) + " and " + format_fixed(hi, 6) +
                      ", got " + format_fixed(v, 6));
    return v;
}
int JsonObject::integer(const std::string& key, int lo, int hi) {
    const json& v = raw(key);
    if (!v.is_number_integer() &&
        !(v.is_number_float() && std::nearbyint(v.get<double>()) == v.get<double>()))
        fail(key, "expected an integer, got " +
                      (v.is_number() ? format_fixed(v.get<double>(), 6) : json_type_name(v)));
    double d = v.get<double>();
    if (d < lo || d > hi)
        fail(key, "must be between " + std::to_string(lo) + " and " + std::to_string(hi) +
                      ", got " + format_fixed(d, 0));
    return static_cast<int>(d);
}
int JsonObject::integer(const std::string& key, int fallback, int lo, int hi) {
    return has(key) ? integer(key, lo, hi) : fallback;
}
bool JsonObject::boolean(const std::string& key, bool fallback) {
    if (!has(key))
        return fallback;
    const json& v = raw(key);
    if (!v.is_boolean())
        fail(key, "expected true or false, got " + json_type_name(v));
    return v.get<bool>();
}
std::string JsonObject::string(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_string())
        fail(key, "expected a string, got " + json_type_name(v));
    return v.get<std::string>();
}
std::string JsonObject::string(const std::string& key, const std::string& fallback) {
    return has(key) ? string(key) : fallback;
}
std::string JsonObject::one_of(const std::string& key, const std::vector<std::string>& allowed,
                               const std::string& fallback) {
    if (!has(key))
        return fallback;
    std::string s = string(key);
    for (const auto& a : allowed)
        if (a == s)
            return s;
    std::string list;
    for (const auto& a : allowed)
        list += (list.empty() ? "" : ", ") + ("\"" + a + "\"");
    std::string near = nearest_word(s, allowed);
    fail(key, "unknown value \"" + s + "\" (expected one of " + list + ")" +
                  (near.empty() ? "" : "; did you mean \"" + near + "\"?"));
}
Vec2 JsonObject::vec2(const std::string& key) {
    return json_vec2(raw(key), m_file, pointer(key));
}
std::optional<Vec2> JsonObject::opt_vec2(const std::string& key) {
    if (!has(key))
        return std::nullopt;
    return vec2(key);
}
JsonObject JsonObject::object(const std::string& key) {
    return JsonObject(raw(key), m_file, pointer(key));
}
const json& JsonObject::array(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_array())
        fail(key, "expected an array, got " + json_type_name(v));
    return v;
}

void JsonObject::finish(const std::vector<std::string>& also_allowed) const {
    for (auto it = m_json.begin(); it != m_json.end(); ++it) {
        const std::string& k = it.key();
        if (m_known.count(k) || k == "$schema" || k == "comment" || k.rfind("//", 0) == 0)
            continue;
        bool allowed = false;
        for (const auto& a : also_allowed)
            allowed = allowed || a == k;
        if (allowed)
            continue;
        std::vector<std::string> known(m_known.begin(), m_known.end());
        known.insert(known.end(), also_allowed.begin(), also_allowed.end());
        std::string near = nearest_word(k, known);
        throw InputError(m_file, pointer(k),
                         "unknown key \"" + k + "\"" +
                             (near.empty() ? "" : "; did you mean \"" + near + "\"?"));
    }
}

} // namespace pdw
