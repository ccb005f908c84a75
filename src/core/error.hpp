#pragma once
// Exception types for bad input and I/O. Libraries throw these; the CLI maps them to exit codes.

#include <stdexcept>
#include <string>

namespace pdw {

/// Base of every error pdwcam reports to the user.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Bad input (design file, preset, G-code): exit code 2. The message names the file and where.
class InputError : public Error {
  public:
    /// `file`: path as the user gave it; `where`: JSON pointer ("/patterns/0/pitch_mm") or
    /// "line:col"; may be empty.
    InputError(const std::string& file, const std::string& where, const std::string& what);
    const std::string& file() const { return m_file; }
    const std::string& where() const { return m_where; }

  private:
    std::string m_file;
    std::string m_where;
};

/// A file could not be read or written: exit code 2.
class IoError : public Error {
  public:
    using Error::Error;
};

} // namespace pdw
