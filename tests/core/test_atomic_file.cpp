#include "core/atomic_file.hpp"
#include "core/error.hpp"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <iterator>
#include <sys/stat.h>
#include <unistd.h>

using namespace pdw;
namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReplaces) {
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_atomic";
    fs::create_directories(dir);
    std::string p = (dir / "out.txt").string();
    auto slurp = [](const std::string& path) {
        std::ifstream in(path);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    write_file_atomically(p, "first");
    EXPECT_EQ(slurp(p), "first");
    write_file_atomically(p, "second");
    EXPECT_EQ(slurp(p), "second");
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

// An output never overwrites a file this run has read, whatever the spelling: the same path,
// "./name", a symlink to it, a hard link (identity is device + inode).
TEST(AtomicFile, RefusesToOverwriteAnInput) {
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_atomic_input";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string in = (dir / "design.json").string();
    { std::ofstream(in) << "{}"; }
    EXPECT_EQ(read_file(in), "{}");
    fs::create_symlink(in, dir / "link.json");
    fs::create_hard_link(in, dir / "hard.json");
    for (const std::string& out : {in, (dir / "." / "design.json").string(),
                                   (dir / "link.json").string(), (dir / "hard.json").string()}) {
        EXPECT_THROW(write_file_atomically(out, "G28"), IoError) << out;
        EXPECT_THROW(check_not_an_input(out), IoError) << out;
    }
    std::ifstream check(in);
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(check), {}), "{}");
    fs::remove_all(dir);
}

// A symlink given as output is written through: its target is replaced, the link stays.
// An input read and then deleted keeps its inode: a new output in its place (the file system
// hands freed inode numbers out again, often at once) is not taken for the input. Before
// inputs were held open, test_batch's resume test failed this way after the tests before it.
TEST(AtomicFile, ADeletedInputsInodeIsNotMistakenForANewOutput) {
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_atomic_reuse";
    fs::remove_all(dir);
    fs::create_directories(dir);
    for (int k = 0; k < 20; ++k) {
        const std::string in = (dir / ("in" + std::to_string(k))).string();
        std::ofstream(in) << "input " << k;
        EXPECT_EQ(read_file(in), "input " + std::to_string(k));
        fs::remove(in);
        const std::string out = (dir / ("out" + std::to_string(k))).string();
        std::ofstream(out) << "old";
        EXPECT_NO_THROW(write_file_atomically(out, "new")) << k;
    }
    fs::remove_all(dir);
}

TEST(AtomicFile, WritesThroughASymlink) {
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_atomic_link";
    fs::remove_all(dir);
    fs::create_directories(dir);
    fs::create_symlink("real.gcode", dir / "out.gcode"); // dangling at first
    write_file_atomically((dir / "out.gcode").string(), "one");
    EXPECT_TRUE(fs::is_symlink(dir / "out.gcode"));
    EXPECT_TRUE(fs::is_regular_file(dir / "real.gcode"));
    write_file_atomically((dir / "out.gcode").string(), "two");
    EXPECT_TRUE(fs::is_symlink(dir / "out.gcode"));
    std::ifstream r(dir / "real.gcode");
    EXPECT_EQ(std::string(std::istreambuf_iterator<char>(r), {}), "two");
    fs::remove_all(dir);
}

// A character device is written directly, never renamed over (as root, renaming over /dev/null
// would destroy the device node); an empty path is an error, not a default.
TEST(AtomicFile, DevicesAreWrittenDirectlyAndEmptyPathsRefused) {
    struct stat before {};
    ASSERT_EQ(::stat("/dev/null", &before), 0);
    write_file_atomically("/dev/null", "G28\n");
    struct stat after {};
    ASSERT_EQ(::stat("/dev/null", &after), 0);
    EXPECT_TRUE(S_ISCHR(after.st_mode));
    EXPECT_EQ(before.st_ino, after.st_ino);
    EXPECT_THROW(write_file_atomically("", "x"), IoError);
    EXPECT_THROW(write_file_atomically(fs::temp_directory_path().string(), "x"), IoError);
}
