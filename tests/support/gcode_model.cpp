#include "support/gcode_model.hpp"

#include "core/atomic_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace pdw::test {

double ParsedMove::length_xyz() const {
    return std::sqrt((x - x0) * (x - x0) + (y - y0) * (y - y0) + (z - z0) * (z - z0));
}

ParsedGcode parse_gcode(const std::string& text) {
    ParsedGcode g;
    std::istringstream in(text);
    std::string raw;
    double x = 0, y = 0, z = 0, f = 0;
    std::string type;
    bool body = false;
    int n = 0;
    while (std::getline(in, raw)) {
        ++n;
        g.lines.push_back(raw);
        if (raw.rfind(";TYPE:", 0) == 0)
            type = raw.substr(6);
        if (raw.rfind("; pdwcam role: ", 0) == 0) // pdwcam's name of the role after ;TYPE:
            type = raw.substr(15);
        if (raw == "; --- pdwcam toolpath ---")
            body = true;
        if (raw == "; --- end of toolpath ---")
            body = false; // the printer's end G-code follows

        std::string code = raw.substr(0, raw.find(';'));
        std::istringstream ws(code);
        std::string cmd;
        ws >> cmd;
        if (cmd.empty())
            continue;
        std::vector<std::pair<char, double>> words;
        std::string w;
        while (ws >> w)
            if (w.size() > 1 && std::isalpha(static_cast<unsigned char>(w[0])))
                words.push_back({w[0], std::atof(w.c_str() + 1)});
        auto val = [&](char c, double& out) {
            for (auto& [k, v] : words)
                if (k == c) {
                    out = v;
                    return true;
                }
            return false;
        };
        if (cmd == "M83")
            g.relative_e = true;
        if (cmd == "M82")
            g.relative_e = false;
        if (cmd == "M109" && !g.m109_line) {
            g.m109_line = n;
            val('S', g.m109_temp);
        }
        if (cmd == "M190" && !g.m190_line) {
            g.m190_line = n;
            val('S', g.m190_temp);
        }
        if (cmd == "G1" || cmd == "G0") {
            ParsedMove m;
            m.line = n;
            m.x0 = x;
            m.y0 = y;
            m.z0 = z;
            val('X', x);
            val('Y', y);
            val('Z', z);
            val('F', f);
            m.x = x;
            m.y = y;
            m.z = z;
            m.f = f;
            double e = 0;
            val('E', e);
            m.e = e;
            m.type = type;
            m.in_body = body;
            if (e > 0 && !g.first_extrusion_line)
                g.first_extrusion_line = n;
            g.moves.push_back(m);
        }
    }
    return g;
}

std::string source_file(const std::string& relative) {
    return read_file(std::string(PDWCAM_SOURCE_DIR) + "/" + relative);
}

std::vector<std::string> example_files() {
    return design_files("examples");
}

std::vector<std::string> design_files(const std::string& dir) {
    std::vector<std::string> out;
    for (const auto& e :
         std::filesystem::directory_iterator(std::string(PDWCAM_SOURCE_DIR) + "/" + dir))
        if (e.path().extension() == ".json")
            out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace pdw::test
