#include "core/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pdw {

void append_fixed(std::string& out, double value, int decimals) {
    static constexpr double POW10[] = {1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9};
    // Beyond ~9e18 after scaling, llround cannot represent the result (found by the design
    // fuzzer: 1e14 at 9 decimals): print those through snprintf.
    if (!std::isfinite(value) || decimals < 0 || decimals > 9 || std::abs(value) >= 1e15 ||
        std::abs(value) * POW10[decimals] >= 9e18) {
        char buf[400];
        std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 9), value);
        std::string s(buf);
        if (s.find('.') != std::string::npos) {
            while (s.back() == '0')
                s.pop_back();
            if (s.back() == '.')
                s.pop_back();
        }
        out += s;
        return;
    }
    // Integer arithmetic: round half away from zero at the requested decimals.
    long long scaled = std::llround(value * POW10[decimals]);
    if (scaled == 0) {
        out += '0';
        return;
    }
    if (scaled < 0) {
        out += '-';
        scaled = -scaled;
    }
    long long unit = static_cast<long long>(POW10[decimals]);
    long long ip = scaled / unit, fp = scaled % unit;
    char buf[32];
    int n = 0;
    do {
        buf[n++] = static_cast<char>('0' + ip % 10);
        ip /= 10;
    } while (ip > 0);
    while (n > 0)
        out += buf[--n];
    if (fp == 0)
        return;
    int d = decimals;
    while (fp % 10 == 0) { // strip trailing zeros
        fp /= 10;
        --d;
    }
    out += '.';
    for (int i = d - 1; i >= 0; --i) {
        buf[i] = static_cast<char>('0' + fp % 10);
        fp /= 10;
    }
    out.append(buf, static_cast<std::size_t>(d));
}

std::string format_fixed(double value, int decimals) {
    std::string s;
    append_fixed(s, value, decimals);
    return s;
}

std::string format_sci(double value, int digits) {
    if (value == 0)
        return "0";
    if (!std::isfinite(value))
        return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.*e", std::clamp(digits, 1, 17) - 1, value);
    return buf;
}

std::string format_number(double value, int decimals) {
    double a = std::abs(value);
    // Fixed where `decimals` show at least one significant digit (0.004 at 2 decimals would
    // print as "0"), scientific elsewhere.
    if (value == 0 || (a >= std::max(1e-3, std::pow(10.0, -decimals)) && a < 1e7))
        return format_fixed(value, decimals);
    return format_sci(value, 3);
}

std::string single_line(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size(); ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        // U+2028 / U+2029 (line and paragraph separators) in UTF-8: E2 80 A8 / E2 80 A9.
        if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
            (static_cast<unsigned char>(text[i + 2]) == 0xA8 ||
             static_cast<unsigned char>(text[i + 2]) == 0xA9)) {
            out += static_cast<unsigned char>(text[i + 2]) == 0xA8 ? "\\u2028" : "\\u2029";
            i += 2;
            continue;
        }
        if (c >= 0x20 && c != 0x7F) {
            out += static_cast<char>(c);
            continue;
        }
        switch (c) {
        case '\n':
            out += "\\n";
            break;
        case '\r':
            out += "\\r";
            break;
        case '\t':
            out += "\\t";
            break;
        default: {
            static const char* HEX = "0123456789abcdef";
            out += "\\x";
            out += HEX[c >> 4];
            out += HEX[c & 15];
        }
        }
    }
    return out;
}

std::string format_point(Vec2 p) {
    return "(" + format_fixed(p.x, 3) + ", " + format_fixed(p.y, 3) + ")";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j)
        prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates) {
    // A prefix of a candidate ("pitch" for "pitch_mm") is the best hint there is.
    if (word.size() >= 3)
        for (const auto& c : candidates)
            if (c.size() > word.size() && c.compare(0, word.size(), word) == 0)
                return c;
    std::string best;
    std::size_t best_d = static_cast<std::size_t>(-1);
    for (const auto& c : candidates) {
        std::size_t d = edit_distance(word, c);
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    // Accept up to a third of the word's length in edits (at least 2).
    std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
    return best_d <= limit ? best : std::string();
}

std::string content_hash(std::string_view data) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : data) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

std::string csv_field(std::string_view text) {
    const std::string s = single_line(text);
    if (s.find_first_of(",\"") == std::string::npos)
        return s;
    std::string out = "\"";
    for (char c : s)
        out += c == '"' ? std::string("\"\"") : std::string(1, c);
    return out + "\"";
}

bool parse_shard(std::string_view text, int& index, int& count) {
    const std::string t(text);
    int i = 0, n = 0;
    char slash = 0;
    if (std::sscanf(t.c_str(), "%d%c%d", &i, &slash, &n) != 3 || slash != '/' || n < 1 || i < 1 ||
        i > n)
        return false;
    index = i - 1;
    count = n;
    return true;
}

} // namespace pdw
