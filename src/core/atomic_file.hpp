#pragma once
// Reading inputs and writing outputs so that a run never destroys what the user has: outputs go
// through a temporary file and a rename (never a partial or clobbered file), through a symlink
// to its target, straight into non-regular files (/dev/null, a FIFO, a terminal), never over a
// file this run has read, and "-" means standard input or output.

#include <string>
#include <string_view>

namespace pdw {

/// Writes `content` to `path` ("-": standard output). Regular files (also behind a symlink,
/// whose target is replaced) are written atomically; a character device or FIFO is written
/// directly. Throws IoError for an empty path, a directory, a write failure, or a path that is
/// (by device and inode) a file this process has read with read_file/note_input.
void write_file_atomically(const std::string& path, std::string_view content);

/// Reads a whole file ("-": standard input) and remembers its identity, so no output of this
/// run can overwrite it. Throws IoError naming the path on failure (missing, a directory).
std::string read_file(const std::string& path);

/// Reads a file this run may replace, an output of an earlier run it checks or updates (the
/// manifest and G-code of `batch --resume`): not remembered as an input.
std::string read_own_output(const std::string& path);

/// Remembers `path` as an input of this run (for inputs read by other means).
void note_input(const std::string& path);

/// Throws IoError when writing `path` would overwrite an input of this run (same device and
/// inode, whatever the spelling or symlinks). For outputs checked before the work starts.
void check_not_an_input(const std::string& path);

/// When data goes to standard output ("-"), call this first: standard output is kept for the
/// data and everything else printed to it (summaries) goes to standard error instead.
void reserve_stdout_for_data();

/// Installs SIGINT/SIGTERM handlers that remove this process's temporary output files and, on
/// a terminal, end the current line before the process dies with the signal.
void install_cleanup_on_signals();

} // namespace pdw
