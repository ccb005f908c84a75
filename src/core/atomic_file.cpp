#include "core/atomic_file.hpp"

#include "core/error.hpp"

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>

namespace pdw {

namespace {

std::mutex g_inputs_mutex;
int g_data_fd = STDOUT_FILENO; ///< where "-" writes
/// The inputs by identity, each with a descriptor held open (up to MAX_HELD_INPUTS): while it is
/// open the file system cannot give the inode to another file, so a new output that happens to
/// get the number of an input deleted since it was read is not mistaken for that input (a
/// batch run or the test suite reads and deletes many files in one process).
constexpr std::size_t MAX_HELD_INPUTS = 256;
std::map<std::pair<dev_t, ino_t>, int>& inputs() {
    static std::map<std::pair<dev_t, ino_t>, int> s;
    return s;
}

// Temporary files in flight, for the signal handler: fixed slots of fixed-size paths (only
// async-signal-safe work in the handler).
constexpr int TEMP_SLOTS = 64;
constexpr std::size_t TEMP_PATH = 4096;
std::array<std::atomic<bool>, TEMP_SLOTS> g_temp_used{};
std::array<std::array<char, TEMP_PATH>, TEMP_SLOTS> g_temp_path{};

int register_temp(const std::string& path) {
    if (path.size() + 1 > TEMP_PATH)
        return -1;
    for (int i = 0; i < TEMP_SLOTS; ++i) {
        bool expected = false;
        if (g_temp_used[i].compare_exchange_strong(expected, true)) {
            std::memcpy(g_temp_path[i].data(), path.c_str(), path.size() + 1);
            return i;
        }
    }
    return -1;
}
void release_temp(int slot) {
    if (slot >= 0)
        g_temp_used[slot] = false;
}

extern "C" void cleanup_and_die(int sig) {
    for (int i = 0; i < TEMP_SLOTS; ++i)
        if (g_temp_used[i])
            ::unlink(g_temp_path[i].data());
    if (::isatty(STDERR_FILENO))
        (void)!::write(STDERR_FILENO, "\n", 1);
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

void write_all(int fd, std::string_view content, const std::string& path) {
    const char* p = content.data();
    std::size_t left = content.size();
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            throw IoError("cannot write " + path + ": " + std::strerror(errno));
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
}

bool is_input(const struct stat& st) {
    std::lock_guard<std::mutex> lock(g_inputs_mutex);
    return inputs().count({st.st_dev, st.st_ino}) != 0;
}

} // namespace

void note_input(const std::string& path) {
    if (path == "-")
        return;
    // Identity from the descriptor held, so the inode is the one kept open.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat st {};
    if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        if (fd >= 0)
            ::close(fd);
        return;
    }
    std::lock_guard<std::mutex> lock(g_inputs_mutex);
    auto& in = inputs();
    const auto [it, added] = in.emplace(std::pair{st.st_dev, st.st_ino}, -1);
    if (added && in.size() <= MAX_HELD_INPUTS)
        it->second = fd;
    else
        ::close(fd);
}

void check_not_an_input(const std::string& path) {
    if (path.empty())
        throw IoError("an output path is empty (give a file name, or - for standard output)");
    struct stat st {};
    if (path != "-" && ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && is_input(st))
        throw IoError("output would overwrite the input " + path +
                      " (the same file; choose another output name)");
}

void write_file_atomically(const std::string& path, std::string_view content) {
    namespace fs = std::filesystem;
    check_not_an_input(path);
    if (path == "-") {
        std::cout.flush();
        std::fflush(stdout);
        write_all(g_data_fd, content, "standard output");
        return;
    }
    // Through a symlink: replace its target, not the link.
    // Through a symlink (a chain of them, even a dangling one): replace its final target.
    fs::path resolved(path);
    for (int depth = 0;; ++depth) {
        struct stat lst {};
        if (::lstat(resolved.c_str(), &lst) != 0 || !S_ISLNK(lst.st_mode))
            break;
        if (depth >= 40)
            throw IoError("cannot write " + path + ": too many levels of symbolic links");
        std::error_code ec;
        fs::path next = fs::read_symlink(resolved, ec);
        if (ec)
            throw IoError("cannot write " + path + ": " + ec.message());
        resolved = next.is_absolute() ? next : resolved.parent_path() / next;
    }
    const std::string target = resolved.string();
    check_not_an_input(target);
    struct stat st {};
    const bool exists = ::stat(target.c_str(), &st) == 0;
    if (exists && S_ISDIR(st.st_mode))
        throw IoError("cannot write " + path + ": is a directory");
    if (exists && !S_ISREG(st.st_mode)) {
        // A device, FIFO or socket: written as it is, never renamed over.
        int fd = ::open(target.c_str(), O_WRONLY | O_NOCTTY);
        if (fd < 0)
            throw IoError("cannot write " + path + ": " + std::strerror(errno));
        try {
            write_all(fd, content, path);
        } catch (...) {
            ::close(fd);
            throw;
        }
        ::close(fd);
        return;
    }
    const fs::path tp(target);
    fs::path dir = tp.parent_path();
    if (dir.empty())
        dir = ".";
    std::string tmpl = (dir / ("." + tp.filename().string() + ".tmp.XXXXXX")).string();
    int fd = ::mkstemp(tmpl.data());
    if (fd < 0)
        throw IoError("cannot write " + path + ": " + std::strerror(errno));
    int slot = register_temp(tmpl);
    try {
        write_all(fd, content, path);
    } catch (...) {
        ::close(fd);
        ::unlink(tmpl.c_str());
        release_temp(slot);
        throw;
    }
    // Keep an existing file's permissions; new files get 0644 less the umask.
    mode_t mode = 0644;
    if (exists) {
        mode = st.st_mode & 07777;
    } else {
        mode_t mask = ::umask(0);
        ::umask(mask);
        mode = 0644 & ~mask;
    }
    ::fchmod(fd, mode);
    if (::close(fd) != 0 || std::rename(tmpl.c_str(), target.c_str()) != 0) {
        int err = errno;
        ::unlink(tmpl.c_str());
        release_temp(slot);
        throw IoError("cannot write " + path + ": " + std::strerror(err));
    }
    release_temp(slot);
}

namespace {

std::string read_whole(const std::string& path) {
    if (path.empty())
        throw IoError("an input path is empty");
    if (path == "-") {
        std::ostringstream ss;
        ss << std::cin.rdbuf();
        return ss.str();
    }
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw IoError("cannot read " + path + ": is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError("cannot read " + path + ": " + std::strerror(errno));
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

} // namespace

std::string read_file(const std::string& path) {
    std::string text = read_whole(path);
    if (path != "-")
        note_input(path);
    return text;
}

std::string read_own_output(const std::string& path) {
    return read_whole(path);
}

void reserve_stdout_for_data() {
    if (g_data_fd != STDOUT_FILENO)
        return;
    std::fflush(stdout);
    int fd = ::dup(STDOUT_FILENO);
    if (fd < 0)
        return;
    g_data_fd = fd;
    ::dup2(STDERR_FILENO, STDOUT_FILENO);
}

void install_cleanup_on_signals() {
    struct sigaction sa {};
    sa.sa_handler = cleanup_and_die;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
}

} // namespace pdw
