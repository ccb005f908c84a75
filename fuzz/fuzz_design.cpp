// libFuzzer target for the design pipeline, structure-aware: the input bytes are a program
// that picks one of the examples and mutates it through its real schema (numbers scaled,
// negated, zeroed or made huge or tiny; keys removed; array elements dropped or duplicated;
// strings swapped for other valid values), then runs parse -> strand graph -> toolpath ->
// G-code -> pdwcam's own lint of that G-code (compile_design with self_lint).
// Every accepted design must give G-code with zero lint errors (a lint error is a
// std::logic_error from compile_design: abort); every refusal must be an InputError that
// names a JSON path or a position.
// Build: cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_design
// Run:   build/fuzz/fuzz/fuzz_design -runs=1000000 -timeout=1 -rss_limit_mb=1024
#include "core/error.hpp"
#include "design/design.hpp"
#include "gcode/compile.hpp"
#include "job/job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using nlohmann::json;

namespace {

const std::vector<json>& examples() {
    static const std::vector<json> all = [] {
        std::vector<json> out;
        std::vector<std::filesystem::path> files;
        for (const auto& e :
             std::filesystem::directory_iterator(std::string(PDWCAM_SOURCE_DIR) + "/examples"))
            if (e.path().extension() == ".json")
                files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const auto& f : files) {
            std::ifstream in(f);
            json j = json::parse(in);
            j.erase("simulation"); // the simulator is not run here
            out.push_back(j);
        }
        return out;
    }();
    return all;
}

struct Reader {
    const std::uint8_t* p;
    std::size_t n, i = 0;
    bool more() const { return i < n; }
    std::uint8_t byte() { return i < n ? p[i++] : 0; }
};

// Every value of the document as (parent, key or index) places, depth first.
void places(json& j, std::vector<std::pair<json*, json::iterator>>& out) {
    if (!j.is_structured())
        return;
    for (auto it = j.begin(); it != j.end(); ++it) {
        out.push_back({&j, it});
        places(*it, out);
    }
}

const char* STRINGS[] = {"fused",  "sliding",   "horizontal", "vertical", "first", "second",
                         "self",   "grid",      "squares",    "circles",  "curve", "polyline",
                         "spline", "F",         "S",          "H",        "V",     "prusa-mk3s",
                         "pla",    "pdw-paper", "",           "x\ny"};

void mutate(json& doc, Reader& r) {
    std::vector<std::pair<json*, json::iterator>> all;
    places(doc, all);
    if (all.empty())
        return;
    auto [parent, it] = all[(r.byte() << 8 | r.byte()) % all.size()];
    json& v = *it;
    const std::uint8_t op = r.byte();
    if (v.is_number()) {
        double x = v.get<double>();
        switch (op % 8) {
        case 0:
            x = -x;
            break;
        case 1:
            x = 0;
            break;
        case 2:
            x *= 1 + (r.byte() - 128) / 64.0;
            break;
        case 3:
            x *= 1e6;
            break;
        case 4:
            x *= 1e-6;
            break;
        case 5:
            x = r.byte();
            break;
        case 6:
            x = x + (r.byte() - 128) / 16.0;
            break;
        default:
            x = std::ldexp(1.0, static_cast<int>(r.byte()) - 128);
            break;
        }
        if (v.is_number_integer() && std::abs(x) < 9e15)
            v = static_cast<long long>(x);
        else
            v = x;
    } else if (v.is_string()) {
        v = STRINGS[op % (sizeof STRINGS / sizeof *STRINGS)];
    } else if (v.is_boolean()) {
        v = !v.get<bool>();
    } else if (v.is_array() && !v.empty()) {
        std::size_t k = r.byte() % v.size();
        if (op % 3 == 0)
            v.erase(v.begin() + static_cast<long>(k));
        else if (op % 3 == 1 && v.size() < 64)
            v.push_back(v[k]);
        else
            std::swap(v[k], v[r.byte() % v.size()]);
    } else if (op % 4 == 0 && parent->is_object()) {
        parent->erase(it);
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto& ex = examples();
    if (ex.empty() || size == 0)
        return 0;
    Reader r{data, size};
    json doc = ex[r.byte() % ex.size()];
    for (int k = 0; k < 8 && r.more(); ++k)
        mutate(doc, r);
    const std::string text = doc.dump();
    if (std::getenv("PDWCAM_FUZZ_PRINT")) // replaying a finding: show the design
        std::fprintf(stderr, "%s\n", text.c_str());
    try {
        pdw::design::Design d = pdw::design::parse_design(text, "fuzz.json");
        (void)pdw::job::compile(d, true); // throws logic_error on lint errors
    } catch (const pdw::InputError& e) {
        const std::string what = e.what();
        // A refusal names where: a JSON path ("/patterns/0/..."), a line:col, or a position.
        if (what.find(": /") == std::string::npos && what.find('(') == std::string::npos &&
            what.find(":1:") == std::string::npos) {
            std::fprintf(stderr, "refusal without a place: %s\n%s\n", what.c_str(), text.c_str());
            std::abort();
        }
    } catch (const pdw::Error&) {
        // I/O: not reached with in-memory designs.
    } catch (const std::logic_error& e) {
        std::fprintf(stderr, "accepted design fails our own lint: %s\n%s\n", e.what(),
                     text.c_str());
        std::abort();
    }
    return 0;
}
