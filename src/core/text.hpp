#pragma once
// Small text helpers shared by the modules: number formatting and "did you mean" suggestions.

#include "core/geometry.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace pdw {

/// Fixed-point formatting with trailing zeros removed ("1.500" -> "1.5", "-0.000" -> "0"),
/// rounding half away from zero. `decimals` in 0..9.
std::string format_fixed(double value, int decimals);
/// The same, appended to `out` (no allocation in the common case).
void append_fixed(std::string& out, double value, int decimals);

/// Scientific notation with `digits` significant digits ("1.2e-09", "3.4e+02"); "0" for 0 and
/// "inf"/"nan" spelt out. For residuals and quantities of unknown magnitude.
std::string format_sci(double value, int digits = 2);
/// A number for messages: fixed with up to `decimals` decimals where that shows it well
/// (max(1e-3, 10^-decimals) <= |v| < 1e7: never a non-zero value printed as "0"), scientific
/// otherwise (never 309 digits).
std::string format_number(double value, int decimals = 3);

/// User text made safe for one line of a text output (a G-code comment, a label): control
/// characters (newline, CR, NUL, tab, DEL, and U+2028/U+2029) are written as visible escapes
/// ("\n", "\x00"), so no user text can start a new line or end a comment.
std::string single_line(std::string_view text);

/// One CSV field (RFC 4180): single_line's text, quoted (with doubled quotes) where it holds a
/// comma or a quote, so every record stays on one line with the header's number of fields.
std::string csv_field(std::string_view text);

/// "i/N" with 1 <= i <= N (`--shard` of batch and inverse, and the shard a result names):
/// i - 1 and N, or false.
bool parse_shard(std::string_view text, int& index, int& count);

/// "(12.345, -6.7)": a position in mm for messages.
std::string format_point(Vec2 p);

/// Levenshtein distance between two strings.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate nearest to `word`, or "" when nothing is reasonably close.
std::string nearest_word(std::string_view word, const std::vector<std::string>& candidates);

/// FNV-1a, 64 bits, as 16 hex digits: a fingerprint of content (not cryptographic), for
/// "unchanged" checks such as `batch --resume`.
std::string content_hash(std::string_view data);

} // namespace pdw
