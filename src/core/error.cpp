#include "core/error.hpp"

namespace pdw {

namespace {
std::string format_input_error(const std::string& file, const std::string& where,
                               const std::string& what) {
    std::string msg = file.empty() ? std::string("<input>") : file;
    if (!where.empty())
        msg += (where.front() == '/' ? ": " : ":") + where;
    msg += ": " + what;
    return msg;
}
} // namespace

InputError::InputError(const std::string& file, const std::string& where, const std::string& what)
    : Error(format_input_error(file, where, what)), m_file(file), m_where(where) {}

} // namespace pdw
