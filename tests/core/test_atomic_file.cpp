#include "core/atomic_file.hpp"
#include "core/error.hpp"

#include <filesystem>
#include <gtest/gtest.h>

using namespace pdw;
namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReplaces) {
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_atomic";
    fs::create_directories(dir);
    std::string p = (dir / "out.txt").string();
    write_file_atomically(p, "first");
    EXPECT_EQ(read_file(p), "first");
    write_file_atomically(p, "second");
    EXPECT_EQ(read_file(p), "second");
    // No temporary files are left behind.
    int files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir))
        ++files;
    EXPECT_EQ(files, 1);
    fs::remove_all(dir);
}

TEST(AtomicFile, FailsCleanlyOnMissingDirectory) {
    EXPECT_THROW(write_file_atomically("/nonexistent-dir-pdwcam/x.gcode", "x"), IoError);
    EXPECT_THROW(read_file("/nonexistent-dir-pdwcam/x.json"), IoError);
}
