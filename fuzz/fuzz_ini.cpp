// libFuzzer target for the PrusaSlicer profile importer (`--printer my.ini`): any bytes as a
// .ini file, read as a printer and as a material preset. Every refusal must be an InputError;
// a printer that is accepted must compile a small design whose G-code then either passes
// pdwcam's own lint or is refused as the preset's fault (an InputError naming its G-code
// line), never an internal error or a crash.
// Build: cmake --preset fuzz && cmake --build --preset fuzz --target fuzz_ini
// Run:   build/fuzz/fuzz/fuzz_ini fuzz/corpus-ini -max_len=4096 -timeout=5 -rss_limit_mb=1024
#include "core/error.hpp"
#include "design/design.hpp"
#include "job/job.hpp"
#include "presets/presets.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

std::string scratch_file() {
    static const std::string path = (std::filesystem::temp_directory_path() /
                                     ("pdwcam_fuzz_ini_" + std::to_string(getpid()) + ".ini"))
                                        .string();
    return path;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace pdw;
    const std::string path = scratch_file();
    { // a plain write: pdwcam's own writer refuses, rightly, to overwrite a file it has read
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        presets::PresetLibrary::material_by_name_or_file(path);
    } catch (const InputError&) {
    }
    bool printer_ok = false;
    try {
        presets::PresetLibrary::printer_by_name_or_file(path);
        printer_ok = true;
    } catch (const InputError&) {
    }
    if (printer_ok) {
        design::PresetChoice choice;
        choice.printer = path;
        try {
            design::Design d = design::load_design(
                std::string(PDWCAM_SOURCE_DIR) + "/tests/golden/small-grid.json", choice);
            job::compile(d); // throws std::logic_error on our own lint failing: a finding
        } catch (const InputError&) {
        }
    }
    return 0;
}
