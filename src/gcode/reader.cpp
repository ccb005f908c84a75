#include "gcode/reader.hpp"

#include <cmath>
#include <cstring>

namespace pdw::gcode {

namespace {

bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r';
}
bool is_digit(char c) {
    return c >= '0' && c <= '9';
}

/// Parses a G-code number at p (sign, digits, one '.', optional exponent is not G-code).
/// Returns the end pointer, or nullptr if no well-formed number starts there.
const char* parse_number(const char* p, const char* end, double& out) {
    const char* s = p;
    bool neg = false;
    if (p < end && (*p == '-' || *p == '+')) {
        neg = *p == '-';
        ++p;
    }
    double v = 0;
    int digits = 0;
    while (p < end && is_digit(*p)) {
        v = v * 10 + (*p - '0');
        ++p;
        ++digits;
    }
    if (p < end && *p == '.') {
        ++p;
        double scale = 0.1;
        while (p < end && is_digit(*p)) {
            v += (*p - '0') * scale;
            scale *= 0.1;
            ++p;
            ++digits;
        }
    }
    if (digits == 0 || digits > 40)
        return nullptr;
    (void)s;
    out = neg ? -v : v;
    return p;
}

} // namespace

GcodeReader::GcodeReader(LineFn on_line, IssueFn on_issue)
    : m_on_line(std::move(on_line)), m_on_issue(std::move(on_issue)) {
    m_buf.reserve(1024);
}

void GcodeReader::issue(Rule rule, const std::string& message) {
    m_on_issue({m_line, rule, message});
}

void GcodeReader::feed(const char* data, std::size_t size) {
    m_bytes += size;
    const char* p = data;
    const char* end = data + size;
    while (p < end) {
        const char* nl =
            static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        const char* stop = nl ? nl : end;
        std::size_t n = static_cast<std::size_t>(stop - p);
        if (!m_overlong) {
            if (m_buf.size() + n > MAX_LINE) {
                m_overlong = true;
                m_overlong_bytes = m_buf.size() + n;
                m_buf.clear();
            } else if (m_buf.empty() && nl) {
                // Fast path: the whole line is inside this chunk.
                ++m_line;
                parse(std::string_view(p, n));
                p = nl + 1;
                continue;
            } else {
                m_buf.append(p, n);
            }
        } else {
            m_overlong_bytes += n;
        }
        if (!nl)
            break;
        ++m_line;
        if (m_overlong) {
            issue(Rule::UnreadableLine, "line is " + std::to_string(m_overlong_bytes) +
                                            " bytes long (at most " + std::to_string(MAX_LINE) +
                                            " are read); the line was skipped");
            m_overlong = false;
        } else {
            parse(m_buf);
        }
        m_buf.clear();
        p = nl + 1;
    }
}

void GcodeReader::finish() {
    if (m_overlong) {
        ++m_line;
        issue(Rule::UnreadableLine, "line is " + std::to_string(m_overlong_bytes) +
                                        " bytes long (at most " + std::to_string(MAX_LINE) +
                                        " are read); the line was skipped");
        m_overlong = false;
    } else if (!m_buf.empty()) {
        ++m_line;
        parse(m_buf);
    }
    m_buf.clear();
}

void GcodeReader::parse(std::string_view line) {
    GcodeLine& g = m_parsed;
    g.number = m_line;
    g.letter = 0;
    g.code = g.subcode = -1;
    g.present = 0;
    g.raw = line;
    g.comment = {};
    g.string_arg = {};
    const char* p = line.data();
    const char* end = p + line.size();
    // Bytes a firmware cannot take: control characters and non-ASCII outside comments.
    const char* code_end = end;
    for (const char* q = p; q < end; ++q)
        if (*q == ';') {
            code_end = q;
            g.comment = std::string_view(q + 1, static_cast<std::size_t>(end - q - 1));
            break;
        }
    for (const char* q = p; q < code_end; ++q) {
        unsigned char c = static_cast<unsigned char>(*q);
        if ((c < 32 && c != '\t' && c != '\r') || c >= 127) {
            issue(Rule::UnreadableLine,
                  "invalid byte 0x" + std::string(1, "0123456789abcdef"[c >> 4]) +
                      std::string(1, "0123456789abcdef"[c & 15]) + " in a command");
            return;
        }
    }
    // Checksum "*nn": XOR of all bytes before '*'.
    for (const char* q = p; q < code_end; ++q)
        if (*q == '*') {
            unsigned x = 0;
            for (const char* r = p; r < q; ++r)
                x ^= static_cast<unsigned char>(*r);
            double want;
            const char* after = parse_number(q + 1, code_end, want);
            if (!after || want != std::floor(want) || want < 0 || want > 255) {
                issue(Rule::Checksum, "malformed checksum");
                return;
            }
            if (static_cast<unsigned>(want) != x) {
                issue(Rule::Checksum, "checksum mismatch (line says " +
                                          std::to_string(static_cast<unsigned>(want)) +
                                          ", the bytes give " + std::to_string(x) + ")");
                return;
            }
            code_end = q;
            break;
        }
    while (p < code_end && is_space(*p))
        ++p;
    // Line number "N123".
    if (p < code_end && (*p == 'N' || *p == 'n')) {
        double n;
        const char* after = parse_number(p + 1, code_end, n);
        if (!after) {
            issue(Rule::Malformed, "malformed line number");
            return;
        }
        p = after;
        while (p < code_end && is_space(*p))
            ++p;
    }
    // Parenthesised comments are removed from the code part.
    g.text = std::string_view(p, static_cast<std::size_t>(code_end - p));
    while (p < code_end) {
        char c = *p;
        if (is_space(c)) {
            ++p;
            continue;
        }
        if (c == '(') {
            const char* close = static_cast<const char*>(
                std::memchr(p, ')', static_cast<std::size_t>(code_end - p)));
            if (!close) {
                issue(Rule::Malformed, "unterminated ( comment");
                return;
            }
            if (g.comment.empty())
                g.comment = std::string_view(p + 1, static_cast<std::size_t>(close - p - 1));
            p = close + 1;
            continue;
        }
        if (c == '"') {
            const char* close = static_cast<const char*>(
                std::memchr(p + 1, '"', static_cast<std::size_t>(code_end - p - 1)));
            if (!close) {
                issue(Rule::Malformed, "unterminated string");
                return;
            }
            g.string_arg = std::string_view(p + 1, static_cast<std::size_t>(close - p - 1));
            p = close + 1;
            continue;
        }
        if (c == '{' || c == '[') {
            issue(Rule::UnexpandedPlaceholder,
                  std::string("unexpanded template placeholder \"") +
                      std::string(
                          p, static_cast<std::size_t>(std::min<std::ptrdiff_t>(code_end - p, 40))) +
                      "\" (a slicer variable that was never filled in)");
            return;
        }
        char up = (c >= 'a' && c <= 'z') ? static_cast<char>(c - 32) : c;
        if (up < 'A' || up > 'Z') {
            issue(Rule::Malformed, std::string("unexpected character '") + c + "'");
            return;
        }
        ++p;
        if (g.letter == 0 && (up == 'G' || up == 'M' || up == 'T')) {
            double v;
            const char* after = parse_number(p, code_end, v);
            if (!after || v < 0) {
                issue(Rule::Malformed, std::string("malformed command number after '") + up + "'");
                return;
            }
            g.letter = up;
            double ip = std::floor(v);
            g.code = ip > 1e6 ? 1000000 : static_cast<int>(ip);
            if (after > p && std::memchr(p, '.', static_cast<std::size_t>(after - p))) {
                const char* dot = static_cast<const char*>(
                    std::memchr(p, '.', static_cast<std::size_t>(after - p)));
                double sub = 0;
                parse_number(dot + 1, after, sub);
                g.subcode = static_cast<int>(std::min(sub, 1e6));
            }
            p = after;
            // Free-text arguments: display messages, firmware version strings, file names.
            if ((g.letter == 'M' &&
                 (g.code == 117 || g.code == 118 || g.code == 115 || g.code == 23 || g.code == 28 ||
                  g.code == 30 || g.code == 486)))
                break;
            continue;
        }
        // A parameter word: letter followed by an optional number (G28 W, M84 with no value).
        if (p < code_end && (*p == '{' || *p == '[')) {
            issue(Rule::UnexpandedPlaceholder,
                  std::string("unexpanded template placeholder \"") +
                      std::string(p - 1, static_cast<std::size_t>(
                                             std::min<std::ptrdiff_t>(code_end - p + 1, 40))) +
                      "\" (a slicer variable that was never filled in)");
            return;
        }
        double v = 0;
        const char* after = parse_number(p, code_end, v);
        if (!after) {
            // Letter alone (flag) is fine if followed by a space or the end, and in G28 by the
            // next axis letter (Prusa's XL profile homes with "G28 XY").
            const bool g28_axes = g.letter == 'G' && g.code == 28 && p < code_end &&
                                  (*p == 'X' || *p == 'Y' || *p == 'Z' || *p == 'W');
            if (p < code_end && !is_space(*p) && *p != '"' && !g28_axes) {
                std::string tok(p - 1, static_cast<std::size_t>(
                                           std::min<std::ptrdiff_t>(code_end - p + 1, 24)));
                bool nonfinite = tok.find("nan") != std::string::npos ||
                                 tok.find("NaN") != std::string::npos ||
                                 tok.find("inf") != std::string::npos;
                issue(Rule::Malformed, std::string(nonfinite ? "non-finite" : "malformed") +
                                           " number in \"" + tok + "\"");
                return;
            }
            v = 0;
            after = p;
        }
        if (!std::isfinite(v)) {
            issue(Rule::Malformed, "non-finite number");
            return;
        }
        g.value[up - 'A'] = v;
        g.present |= 1u << (up - 'A');
        p = after;
    }
    m_on_line(g);
}

} // namespace pdw::gcode
