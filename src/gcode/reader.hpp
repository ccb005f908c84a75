#pragma once
// A streaming reader of the Marlin / Prusa-firmware G-code dialect. Feed it bytes in chunks of
// any size; it calls back once per line with the parsed words. Constant memory: a line longer
// than MAX_LINE bytes is reported and skipped, not stored. Never throws on any input bytes.

#include "gcode/lint_rules.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace pdw::gcode {

/// One parsed line. Words are indexed by letter ('A'..'Z'); `code` is the number after G/M/T.
struct GcodeLine {
    std::uint64_t number = 0; ///< 1-based line number in the file
    char letter = 0;          ///< 'G', 'M', 'T', or 0 for a line without a command
    int code = -1;            ///< e.g. 1 for G1, 862 for M862.3
    int subcode = -1;         ///< e.g. 3 for M862.3, -1 if none
    std::array<double, 26> value{};
    std::uint32_t present = 0;   ///< bit i: letter 'A' + i present
    std::string_view text;       ///< the code part (without comment, line number, checksum)
    std::string_view comment;    ///< text after ';' (without the ';'), or inside ( )
    std::string_view string_arg; ///< quoted argument, e.g. M862.3 P "MK3S" -> MK3S
    std::string_view raw;        ///< the whole line as read (may be truncated for long lines)

    bool has(char c) const { return present & (1u << (c - 'A')); }
    double get(char c, double fallback = 0) const { return has(c) ? value[c - 'A'] : fallback; }
    bool is(char l, int c, int sub = -1) const {
        return letter == l && code == c && (sub < 0 || subcode == sub);
    }
};

/// A problem the reader found in a line (malformed number, checksum, bytes, length).
struct ReadIssue {
    std::uint64_t line = 0;
    Rule rule = Rule::Malformed;
    std::string message;
};

class GcodeReader {
  public:
    static constexpr std::size_t MAX_LINE = std::size_t{16} * 1024;
    using LineFn = std::function<void(const GcodeLine&)>;
    using IssueFn = std::function<void(const ReadIssue&)>;

    GcodeReader(LineFn on_line, IssueFn on_issue);
    /// Feeds the next chunk of the file.
    void feed(const char* data, std::size_t size);
    /// Ends the input (a last line without a newline is parsed).
    void finish();
    std::uint64_t lines() const { return m_line; }
    std::uint64_t bytes() const { return m_bytes; }

  private:
    void parse(std::string_view line);
    void issue(Rule rule, const std::string& message);

    LineFn m_on_line;
    IssueFn m_on_issue;
    std::string m_buf; ///< the current partial line (at most MAX_LINE bytes)
    bool m_overlong = false;
    std::uint64_t m_line = 0, m_bytes = 0, m_overlong_bytes = 0;
    GcodeLine m_parsed;
};

} // namespace pdw::gcode
