#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "presets/presets.hpp"

#include <algorithm>
#include <filesystem>
#include <gtest/gtest.h>

using namespace pdw;
using namespace pdw::presets;

namespace {
std::string error_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}
} // namespace

TEST(Presets, EmbeddedPresetsAreListedAndParse) {
    auto list = PresetLibrary::list();
    auto has = [&](const std::string& kind, const std::string& name) {
        for (const auto& p : list)
            if (p.kind == kind && p.name == name)
                return true;
        return false;
    };
    EXPECT_TRUE(has("printer", "prusa-mk3s"));
    EXPECT_TRUE(has("material", "pla"));
    EXPECT_TRUE(has("process", "pdw-paper"));
    Printer p = PresetLibrary::printer("\"prusa-mk3s\"", "d.json", "/printer", "");
    EXPECT_DOUBLE_EQ(p.bed_x.max, 250);
    EXPECT_DOUBLE_EQ(p.limit_y.min, -4);
    EXPECT_DOUBLE_EQ(p.limit_y.max, 212.5);
    EXPECT_DOUBLE_EQ(p.max_feed_mm_per_s.z, 12);
    Material m = PresetLibrary::material("\"pla\"", "d.json", "/material", "");
    EXPECT_DOUBLE_EQ(m.nozzle_temp_c, 180);
    EXPECT_DOUBLE_EQ(m.bed_temp_c, 60);
    Process pr = PresetLibrary::process("{}", "d.json", "/process", "");
    EXPECT_EQ(pr.name, "pdw-paper");
    EXPECT_DOUBLE_EQ(pr.strand_width_mm, 0.5);
    EXPECT_DOUBLE_EQ(pr.channel_height_mm, 1.0); // 2 x strand width
    EXPECT_DOUBLE_EQ(pr.strand_feed_mm_per_min, 600);
    EXPECT_DOUBLE_EQ(pr.channel_feed_mm_per_min, 300);
}

// An embedded preset can inherit another: pdw-authors is pdw-paper with the authors' 12 mm
// anchors and 0.5 mm of air under lifted sliders; a design names it like any other preset.
TEST(Presets, TheAuthorsProcessInheritsThePaperOne) {
    Process a = PresetLibrary::process("\"pdw-authors\"", "d.json", "/process", "");
    Process paper = PresetLibrary::process("{}", "d.json", "/process", "");
    EXPECT_EQ(a.name, "pdw-authors");
    EXPECT_DOUBLE_EQ(a.anchor_mm, 12);
    EXPECT_DOUBLE_EQ(a.lift_gap_mm, 0.5);
    EXPECT_NE(a.anchor_mm, paper.anchor_mm);
    EXPECT_DOUBLE_EQ(a.strand_width_mm, paper.strand_width_mm);
    EXPECT_DOUBLE_EQ(a.channel_feed_mm_per_min, paper.channel_feed_mm_per_min);
    Process over = PresetLibrary::process(R"({"inherits": "pdw-authors", "anchor_mm": 8})",
                                          "d.json", "/process", "");
    EXPECT_DOUBLE_EQ(over.anchor_mm, 8);
    EXPECT_DOUBLE_EQ(over.lift_gap_mm, 0.5);
}

TEST(Presets, ProcessOverridesInheritThePaperValues) {
    Process pr = PresetLibrary::process(
        R"({"strand_width_mm": 0.6, "channel_feed_mm_per_min": 200})", "d.json", "/process", "");
    EXPECT_DOUBLE_EQ(pr.strand_width_mm, 0.6);
    EXPECT_DOUBLE_EQ(pr.channel_height_mm, 1.2);
    EXPECT_DOUBLE_EQ(pr.channel_feed_mm_per_min, 200);
    EXPECT_DOUBLE_EQ(pr.strand_feed_mm_per_min, 600);
    EXPECT_EQ(pr.name, "pdw-paper+overrides");
    EXPECT_NE(error_of([] {
                  PresetLibrary::process(R"({"strand_widht_mm": 0.6})", "d.json", "/process", "");
              }).find("did you mean \"strand_width_mm\""),
              std::string::npos);
    EXPECT_NE(error_of([] {
                  PresetLibrary::process(R"({"channel_max_height_mm": 0.8})", "d.json", "/process",
                                         "");
              }).find("can enclose a lifted strand"),
              std::string::npos);
}

TEST(Presets, UnknownNamesSuggestAndFilesInherit) {
    std::string e =
        error_of([] { PresetLibrary::printer("\"prusa-mk3\"", "d.json", "/printer", ""); });
    EXPECT_NE(
        e.find(
            "d.json: /printer: unknown printer preset \"prusa-mk3\"; did you mean \"prusa-mk3s\"?"),
        std::string::npos)
        << e;
    namespace fs = std::filesystem;
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_presets";
    fs::create_directories(dir);
    write_file_atomically(
        (dir / "tall.json").string(),
        R"({"kind": "printer", "inherits": "prusa-mk3s", "name": "tall", "max_height_mm": 180})");
    Printer p = PresetLibrary::printer("\"tall.json\"", "d.json", "/printer", dir.string());
    EXPECT_EQ(p.name, "tall");
    EXPECT_DOUBLE_EQ(p.max_height_mm, 180);
    EXPECT_DOUBLE_EQ(p.bed_x.max, 250);
    write_file_atomically(
        (dir / "bad.json").string(),
        R"({"kind": "printer", "inherits": "prusa-mk3s", "bed_mm": {"x": [0, 300], "y": [0, 210]}})");
    e = error_of(
        [&] { PresetLibrary::printer("\"bad.json\"", "d.json", "/printer", dir.string()); });
    EXPECT_NE(e.find("inside the travel limits"), std::string::npos) << e;
    e = error_of(
        [&] { PresetLibrary::printer("\"missing.json\"", "d.json", "/printer", dir.string()); });
    EXPECT_NE(e.find("cannot read"), std::string::npos) << e;
    e = error_of(
        [] { PresetLibrary::material(R"({"kind": "printer"})", "d.json", "/material", ""); });
    EXPECT_NE(e.find("expected a material preset"), std::string::npos) << e;
    // Files inheriting from each other: the message names the cycle.
    write_file_atomically((dir / "a.json").string(),
                          R"({"kind": "printer", "inherits": "b.json"})");
    write_file_atomically((dir / "b.json").string(),
                          R"({"kind": "printer", "inherits": "a.json"})");
    e = error_of([&] { PresetLibrary::printer("\"a.json\"", "d.json", "/printer", dir.string()); });
    EXPECT_NE(e.find("preset inheritance cycle: "), std::string::npos) << e;
    EXPECT_NE(e.find("a.json -> "), std::string::npos) << e;
    EXPECT_NE(e.find("b.json -> "), std::string::npos) << e;
    fs::remove_all(dir);
}

TEST(Presets, TemplatesExpandKnownPlaceholdersOnly) {
    std::vector<std::pair<std::string, std::string>> vars = {{"nozzle_temp_c", "180"}};
    EXPECT_EQ(presets::expand_template("M109 S{nozzle_temp_c}", vars, "p"), "M109 S180");
    EXPECT_NE(error_of([&] {
                  presets::expand_template("M109 S{nozzle_temp}", vars, "p");
              }).find("did you mean {nozzle_temp_c}"),
              std::string::npos);
    EXPECT_NE(error_of([&] {
                  presets::expand_template("M109 S{nozzle", vars, "p");
              }).find("unterminated"),
              std::string::npos);
}

// ---- PrusaSlicer profiles (.ini) ----

namespace {
namespace fs = std::filesystem;

/// A printer profile as PrusaSlicer writes one (flat key = value lines, G-code on one line
/// with \n escapes, normal,silent pairs for the machine limits).
const char* MY_PRINTER_INI = R"(# generated by PrusaSlicer 2.9.0 on 2026-12-01 at 10:00:00 UTC
bed_shape = 0x0,220x0,220x200,0x200
max_print_height = 250
nozzle_diameter = 0.4
printer_model = MYPRINTER
machine_max_acceleration_e = 5000,5000
machine_max_acceleration_extruding = 1500,1250
machine_max_acceleration_retracting = 1500,1250
machine_max_acceleration_travel = 0,1250
machine_max_acceleration_x = 1000,960
machine_max_acceleration_y = 1000,960
machine_max_acceleration_z = 200,200
machine_max_feedrate_e = 120,120
machine_max_feedrate_x = 200,100
machine_max_feedrate_y = 200,100
machine_max_feedrate_z = 12,12
machine_max_jerk_e = 4.5,4.5
machine_max_jerk_x = 8,8
machine_max_jerk_y = 8,8
machine_max_jerk_z = 0.4,0.4
start_gcode = M862.3 P \"[printer_model]\" ; printer model check\nM862.1 P[nozzle_diameter]\nG90\nM83\nM104 S[first_layer_temperature]\nM140 S[first_layer_bed_temperature]\nM190 S{first_layer_bed_temperature[0]}\nM109 S{first_layer_temperature[initial_tool]}\nG28\nG29\nM204 T[machine_max_acceleration_travel]\nG1 Z0.2 F720\nG1 Y-3 F1000 ; [go outside print area]\nG92 E0\nG1 X60 E9 F1000\nG1 X100 E12.5 F1000\nG92 E0
end_gcode = M104 S0\nM140 S0\nG1 X0 Y210 F3000\nM84
)";

fs::path ini_dir() {
    fs::path dir = fs::temp_directory_path() / "pdwcam_test_ini";
    fs::create_directories(dir);
    return dir;
}

std::string write_ini(const std::string& name, const std::string& text) {
    std::string p = (ini_dir() / name).string();
    write_file_atomically(p, text);
    return p;
}
} // namespace

TEST(PrusaIni, APrinterProfileBecomesAPrinterPreset) {
    const std::string path = write_ini("my-printer.ini", MY_PRINTER_INI);
    Printer p = PresetLibrary::printer_by_name_or_file(path);
    EXPECT_EQ(p.name, "my-printer");
    EXPECT_EQ(p.model, "MYPRINTER");
    EXPECT_DOUBLE_EQ(p.nozzle_diameter_mm, 0.4);
    EXPECT_DOUBLE_EQ(p.bed_x.max, 220);
    EXPECT_DOUBLE_EQ(p.bed_y.max, 200);
    EXPECT_DOUBLE_EQ(p.max_height_mm, 250);
    // Machine limits: the normal-mode (first) values; travel 0 means "as extruding".
    EXPECT_DOUBLE_EQ(p.max_feed_mm_per_s.x, 200);
    EXPECT_DOUBLE_EQ(p.max_feed_mm_per_s.z, 12);
    EXPECT_DOUBLE_EQ(p.max_accel_mm_per_s2.x, 1000);
    EXPECT_DOUBLE_EQ(p.accel_extruding, 1500);
    EXPECT_DOUBLE_EQ(p.accel_travel, 1500);
    EXPECT_DOUBLE_EQ(p.jerk_mm_per_s.z, 0.4);
    // Travel limits and the purge area from where the start / end G-code go.
    EXPECT_DOUBLE_EQ(p.limit_y.min, -3);
    EXPECT_DOUBLE_EQ(p.limit_y.max, 210);
    // The intro line from (0, -3) to (100, -3), widened by the 0.4 mm bead.
    EXPECT_DOUBLE_EQ(p.purge_x.min, -0.4);
    EXPECT_DOUBLE_EQ(p.purge_x.max, 100.4);
    EXPECT_DOUBLE_EQ(p.purge_y.min, -3.4);
    EXPECT_DOUBLE_EQ(p.position_after_start.x, 100);
    EXPECT_DOUBLE_EQ(p.position_after_start.y, -3);
    // PrusaSlicer's placeholders become pdwcam's; the profile's own keys their values; a
    // bracket in a comment stays.
    ASSERT_GE(p.start_gcode.size(), 13u);
    EXPECT_EQ(p.start_gcode[0], "M862.3 P \"{printer_model}\" ; printer model check");
    EXPECT_EQ(p.start_gcode[1], "M862.1 P{nozzle_diameter_mm}");
    EXPECT_EQ(p.start_gcode[4], "M104 S{nozzle_temp_c}");
    EXPECT_EQ(p.start_gcode[6], "M190 S{bed_temp_c}");
    EXPECT_EQ(p.start_gcode[7], "M109 S{nozzle_temp_c}");
    EXPECT_EQ(p.start_gcode[10], "M204 T0");
    EXPECT_EQ(p.start_gcode[12], "G1 Y-3 F1000 ; [go outside print area]");
}

TEST(PrusaIni, ABundleSectionIsChosenByNameWithItsInheritance) {
    std::string text = MY_PRINTER_INI;
    // Split into an abstract parent and two printers; max_print_height only in the parent.
    text.replace(text.find("bed_shape"), 0, "[printer:*common*]\n");
    text += "\n[printer:Mine 0.6]\ninherits = *common*\nnozzle_diameter = 0.6\n"
            "\n[printer:Mine tall]\ninherits = Mine 0.6\nmax_print_height = 300\n";
    const std::string path = write_ini("bundle.ini", text);
    Printer p = PresetLibrary::printer_by_name_or_file(path + "#Mine tall");
    EXPECT_EQ(p.name, "Mine tall");
    EXPECT_DOUBLE_EQ(p.nozzle_diameter_mm, 0.6);
    EXPECT_DOUBLE_EQ(p.max_height_mm, 300);
    EXPECT_DOUBLE_EQ(p.bed_x.max, 220);
    const std::string e = error_of([&] { PresetLibrary::printer_by_name_or_file(path); });
    EXPECT_NE(e.find("holds 2 printer profiles (Mine 0.6, Mine tall): pick one with"),
              std::string::npos)
        << e;
    const std::string e2 =
        error_of([&] { PresetLibrary::printer_by_name_or_file(path + "#Nope"); });
    EXPECT_NE(e2.find("inherits \"Nope\", which this file does not define"), std::string::npos)
        << e2;
}

// "inherits = A; B; C" (PrusaSlicer's bundles): the parents in order, a later one's keys over an
// earlier one's, the profile's own over all of them.
TEST(PrusaIni, SeveralParentsApplyInOrder) {
    std::string text = MY_PRINTER_INI;
    text.replace(text.find("bed_shape"), 0, "[printer:*common*]\n");
    text += "\n[printer:*tall*]\nmax_print_height = 300\nnozzle_diameter = 0.8\n"
            "\n[printer:*taller*]\nmax_print_height = 320\n"
            "\n[printer:Mine]\ninherits = *common*; *tall*;*taller*\nnozzle_diameter = 0.6\n";
    Printer p = PresetLibrary::printer_by_name_or_file(write_ini("parents.ini", text));
    EXPECT_EQ(p.name, "Mine");
    EXPECT_DOUBLE_EQ(p.max_height_mm, 320);      // *taller* over *tall* over *common*'s 250
    EXPECT_DOUBLE_EQ(p.nozzle_diameter_mm, 0.6); // its own over *tall*'s
    EXPECT_DOUBLE_EQ(p.bed_x.max, 220);          // *common*'s alone
}

// In the G-code values, a '[' that no ']' closes is text (an M117 message), while a '{' that no
// '}' closes is an error naming the line.
TEST(PrusaIni, UnclosedBracketsInGcode) {
    std::string text = MY_PRINTER_INI;
    text.replace(text.find("G28\\n"), 5, "M117 [homing\\nG28\\n");
    Printer p = PresetLibrary::printer_by_name_or_file(write_ini("bracket.ini", text));
    EXPECT_NE(std::find(p.start_gcode.begin(), p.start_gcode.end(), "M117 [homing"),
              p.start_gcode.end());
    text.replace(text.find("M117 [homing"), 12, "M117 {homing");
    const std::string path = write_ini("brace.ini", text);
    const std::string e = error_of([&] { PresetLibrary::printer_by_name_or_file(path); });
    EXPECT_NE(e.find("brace.ini:start_gcode line 9: an unterminated { in: M117 {homing"),
              std::string::npos)
        << e;
}

TEST(PrusaIni, WhatCannotBeImportedIsAClearError) {
    auto err = [](const std::string& name, const std::string& text) {
        const std::string path = write_ini(name, text);
        return error_of([&] { PresetLibrary::printer_by_name_or_file(path); });
    };
    auto with = [](std::string from, const std::string& what, const std::string& by) {
        from.replace(from.find(what), what.size(), by);
        return from;
    };
    std::string e =
        err("macro.ini", with(MY_PRINTER_INI, "G28\\n", "{if layer_z > 1}G28{endif}\\n"));
    EXPECT_NE(e.find("macro.ini:start_gcode line 9: uses the PrusaSlicer macro {if layer_z > 1}"),
              std::string::npos)
        << e;
    e = err("unknown.ini", with(MY_PRINTER_INI, "M84", "M84 ; [max_layer_z]x {max_layer_z}"));
    EXPECT_NE(e.find("end_gcode line 4: uses the placeholder [max_layer_z], which pdwcam cannot "
                     "fill (it fills "),
              std::string::npos)
        << e;
    e = err("round.ini", with(MY_PRINTER_INI, "0x0,220x0,220x200,0x200", "0x0,220x0,110x200"));
    EXPECT_NE(e.find("round.ini:bed_shape: \"0x0,220x0,110x200\" is not a rectangle"),
              std::string::npos)
        << e;
    e = err("noheight.ini", with(MY_PRINTER_INI, "max_print_height = 250\n", ""));
    EXPECT_NE(e.find("noheight.ini:max_print_height: is missing"), std::string::npos) << e;
    e = err("notini.ini", "{\"kind\": \"printer\"}\n");
    EXPECT_NE(e.find("expected \"key = value\""), std::string::npos) << e;
    // A model pdwcam has a preset for: the message says so.
    e = err("mk4.ini",
            with(with(MY_PRINTER_INI, "MYPRINTER", "MK4S"), "G28\\n", "{if 1}G28{endif}\\n"));
    EXPECT_NE(e.find("or use the embedded preset prusa-mk4s"), std::string::npos) << e;
}

TEST(PrusaIni, WhatAProfileDoesNotHoldComesFromThePresetOfItsModel) {
    std::string text = MY_PRINTER_INI;
    text.replace(text.find("MYPRINTER"), 9, "MK4S");
    Printer p = PresetLibrary::printer_by_name_or_file(write_ini("my-mk4s.ini", text));
    Printer mk4s = PresetLibrary::printer_by_name_or_file("prusa-mk4s");
    EXPECT_EQ(p.model, "MK4S");
    EXPECT_DOUBLE_EQ(p.min_extrusion_temp_c, mk4s.min_extrusion_temp_c);
    EXPECT_DOUBLE_EQ(p.max_nozzle_temp_c, mk4s.max_nozzle_temp_c);
    EXPECT_DOUBLE_EQ(p.max_bed_temp_c, mk4s.max_bed_temp_c);
    EXPECT_DOUBLE_EQ(p.nozzle_tip_diameter_mm, mk4s.nozzle_tip_diameter_mm);
    // Without a preset for the model: Buddy's 170 C cold-extrusion limit.
    Printer other = PresetLibrary::printer_by_name_or_file(write_ini("mine.ini", MY_PRINTER_INI));
    EXPECT_DOUBLE_EQ(other.min_extrusion_temp_c, 170);
}

TEST(PrusaIni, AFilamentProfileBecomesAMaterialPreset) {
    const std::string path =
        write_ini("my-pla.ini", "temperature = 205\nfirst_layer_temperature = 215\n"
                                "bed_temperature = 55,55\nfirst_layer_bed_temperature = 60\n"
                                "filament_density = 1.25\nfilament_max_volumetric_speed = 0\n");
    Material m = PresetLibrary::material_by_name_or_file(path);
    EXPECT_EQ(m.name, "my-pla");
    EXPECT_DOUBLE_EQ(m.nozzle_temp_c, 215) << "a weave is one first layer";
    EXPECT_DOUBLE_EQ(m.bed_temp_c, 60);
    EXPECT_DOUBLE_EQ(m.density_g_per_cm3, 1.25);
    EXPECT_DOUBLE_EQ(m.max_volumetric_flow_mm3_per_s, 15) << "0 is PrusaSlicer's 'no limit'";
    EXPECT_FALSE(m.nozzle_temp_deliberate);
}

TEST(Presets, APrinterPresetCannotShiftTheCoordinatesOrHoldAbsurdLimits) {
    auto printer = [](const std::string& over) {
        return error_of([&] {
            PresetLibrary::printer(R"({"inherits": "prusa-mk3s", )" + over + "}", "p.json",
                                   "/printer", "");
        });
    };
    EXPECT_NE(printer(R"("start_gcode": ["G28", "G92 X0 Y200 ; home"])")
                  .find("/printer/start_gcode/1: \"G92 X0 Y200 ; home\" redefines the X position"),
              std::string::npos);
    EXPECT_EQ(printer(R"("start_gcode": ["G28", "G92 E0"])"), "(no error)");
    EXPECT_NE(
        printer(
            R"("acceleration_mm_per_s2": {"extruding": 1000, "retract": 1e250, "travel": 1000})")
            .find("retract: 1.00e+250 is beyond any printer's machine limits"),
        std::string::npos);
    EXPECT_NE(printer(R"("max_feed_mm_per_s": {"x": 200, "y": 200, "z": 12, "e": 1e9})")
                  .find("max_feed_mm_per_s/e"),
              std::string::npos);
}
