#pragma once
#include <string>
#include <string_view>

namespace pdw {

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so a
/// failed run never leaves a partial or clobbered file. Throws IoError.
void write_file_atomically(const std::string& path, std::string_view content);

/// Reads a whole file. Throws IoError naming the path on failure.
std::string read_file(const std::string& path);

} // namespace pdw
