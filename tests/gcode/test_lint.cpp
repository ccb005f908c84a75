// Every lint rule with a snippet that passes and one that fails; the reference files; our own
// output; robustness on junk input.
#include "core/text.hpp"
#include "gcode/compile.hpp"
#include "gcode/lint.hpp"
#include "gcode/nozzle_body.hpp"
#include "job/job.hpp"
#include "support/gcode_model.hpp"

#include <cstdlib>
#include <filesystem>
#include <gtest/gtest.h>
#include <random>
#include <sstream>

using namespace pdw;
using namespace pdw::gcode;

namespace {

LintOptions mk3s() {
    LintOptions o;
    o.printer = presets::PresetLibrary::printer("\"prusa-mk3s\"", "t", "", "");
    o.material = presets::PresetLibrary::material("\"pla\"", "t", "", "");
    return o;
}

LintReport lint_text(const std::string& text, const LintOptions& o = mk3s()) {
    std::istringstream in(text);
    return lint_stream(in, o);
}

std::uint64_t count(const LintReport& r, const std::string& rule) {
    auto it = r.count_by_rule.find(rule);
    return it == r.count_by_rule.end() ? 0 : it->second;
}

// Heated, homed, relative E, at 215 C (not near the cold limit), motors and heaters off at the end.
const std::string START = "M83\nM104 S215\nM140 S60\nM190 S60\nM109 S215\nG28 W\nG1 Z0.2 F720\n";
const std::string END = "M104 S0\nM140 S0\nM107\nM84\n";

std::string framed(const std::string& body) {
    return START + body + END;
}

} // namespace

TEST(LintRules, CleanJobHasNoFindings) {
    LintReport r = lint_text(framed("G1 X10 Y10 F3000\nG1 X20 Y10 E0.4 F1200\n"));
    EXPECT_EQ(r.errors, 0u);
    EXPECT_EQ(r.warnings, 0u);
}

TEST(LintRules, E001_ExtrusionOutsideTheBed) {
    EXPECT_EQ(count(lint_text(framed("G1 X240 Y10 F3000\nG1 X249 Y10 E0.4\n")), "E001"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 X240 Y10 F3000\nG1 X252 Y10 E0.4\n")), "E001"), 1u);
    // Half the line width counts: a strand centred 0.1 mm inside the edge sticks out.
    EXPECT_EQ(count(lint_text(framed("G1 X240 Y10 F3000\nG1 X249.9 Y10 E0.4\n")), "E001"), 1u);
    // The purge area in front of the bed is allowed.
    EXPECT_EQ(count(lint_text(framed("G1 X0 Y-3 F3000\nG1 X60 Y-3 E9 F1000\n")), "E001"), 0u);
}

TEST(LintRules, E002_OutsideTheFirmwareTravelLimits) {
    EXPECT_EQ(count(lint_text(framed("G1 X254 Y-3.9 F3000\n")), "E002"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 X256 F3000\n")), "E002"), 1u);
    EXPECT_EQ(count(lint_text(framed("G1 Y-36.8 F3000\n")), "E002"), 1u);
    EXPECT_EQ(count(lint_text(framed("G1 Z0.1 F720\n")), "E002"), 1u);
}

TEST(LintRules, E003_AboveTheMaximumHeight) {
    LintOptions o = mk3s();
    o.printer.max_height_mm = 180;
    EXPECT_EQ(count(lint_text(framed("G1 Z179 F720\n"), o), "E003"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 Z185 F720\n"), o), "E003"), 1u);
}

TEST(LintRules, E004_ColdExtrusion) {
    EXPECT_EQ(count(lint_text("M83\nG28\nM109 S200\nG1 X10 E1 F600\n" + END), "E004"), 0u);
    EXPECT_EQ(count(lint_text("M83\nG28\nM104 S200\nG1 X10 E1 F600\n" + END), "E004"), 1u)
        << "heated but not waited for";
    EXPECT_EQ(count(lint_text("M83\nG28\nM109 S170\nG1 X10 E1 F600\n" + END), "E004"), 1u)
        << "below the cold-extrusion limit";
}

TEST(LintRules, E005_TemperatureAboveTheMaxima) {
    EXPECT_EQ(count(lint_text(framed("M104 S300\n")), "E005"), 0u);
    EXPECT_EQ(count(lint_text(framed("M104 S310\n")), "E005"), 1u);
    EXPECT_EQ(count(lint_text(framed("M140 S130\n")), "E005"), 1u);
}

TEST(LintRules, E006_MotionBeforeHoming) {
    EXPECT_EQ(count(lint_text(framed("G1 X10 F3000\n")), "E006"), 0u);
    EXPECT_EQ(count(lint_text("M83\nG1 X10 F3000\nG28\n" + END), "E006"), 1u);
}

TEST(LintRules, E007_ExtrusionBeforeTheExtrusionMode) {
    EXPECT_EQ(count(lint_text(framed("G1 X20 E1 F600\n")), "E007"), 0u);
    EXPECT_EQ(count(lint_text("M109 S215\nG28\nG1 X20 E1 F600\nM83\n" + END), "E007"), 1u);
}

TEST(LintRules, E008_ExtrusionTooLong) {
    EXPECT_EQ(count(lint_text(framed("G1 E150 F300\n")), "E008"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 E250 F300\n")), "E008"), 1u);
}

TEST(LintRules, E009_PrinterCheckMismatch) {
    EXPECT_EQ(count(lint_text(framed("M862.3 P \"MK3S\"\nM862.1 P0.4\n")), "E009"), 0u);
    EXPECT_EQ(count(lint_text(framed("M862.3 P \"MK4\"\n")), "E009"), 1u);
    EXPECT_EQ(count(lint_text(framed("M862.1 P0.6\n")), "E009"), 1u);
}

TEST(LintRules, E010_CommandsThatChangeFirmwareSettings) {
    EXPECT_EQ(count(lint_text(framed("M115 U3.13.2\n")), "E010"), 0u);
    EXPECT_EQ(count(lint_text(framed("M500\nM502\nM302 P1\n")), "E010"), 3u);
}

TEST(LintRules, E011_MalformedAndNonFiniteNumbers) {
    EXPECT_EQ(count(lint_text(framed("G1 X10.5 Y-3 F3000\nG1X11Y-2F3000\n")), "E011"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 X1..2\n")), "E011"), 1u);
    EXPECT_EQ(count(lint_text(framed("G1 Xnan\n")), "E011"), 1u);
    EXPECT_EQ(count(lint_text(framed("G1 X10 Finf\n")), "E011"), 1u);
    EXPECT_EQ(count(lint_text(framed("G1 X10 F0\n")), "E011"), 1u);
    // A command letter without its number.
    EXPECT_EQ(count(lint_text(framed("G X10\n")), "E011"), 1u);
    EXPECT_EQ(count(lint_text(framed("M-3\n")), "E011"), 1u);
}

// Lower-case commands and words read as upper-case ones (the firmware's parser does).
TEST(LintRules, LowerCaseGcodeReadsAsUpperCase) {
    const LintReport upper = lint_text(framed("G1 X10 Y10 F3000\nG1 X20 Y12 E0.4 F1200\n"));
    const LintReport lower = lint_text(framed("g1 x10 y10 f3000\ng1 x20 y12 e0.4 f1200\n"));
    EXPECT_EQ(lower.errors, 0u);
    EXPECT_EQ(lower.warnings, upper.warnings);
    EXPECT_DOUBLE_EQ(lower.stats.filament_mm, upper.stats.filament_mm);
    EXPECT_DOUBLE_EQ(lower.stats.extrusion_bbox.x_max, 20);
    EXPECT_DOUBLE_EQ(lower.stats.extrusion_bbox.y_max, 12);
}

TEST(LintRules, E012_UnexpandedPlaceholders) {
    EXPECT_EQ(count(lint_text(framed("M104 S215 ; {comment} is fine\n")), "E012"), 0u);
    EXPECT_EQ(count(lint_text(framed("M104 S{temperature}\n")), "E012"), 1u);
    EXPECT_EQ(count(lint_text(framed("M104 S[first_layer_temperature]\n")), "E012"), 1u);
    // The message quotes the word from its letter on.
    const LintReport r = lint_text(framed("G1 X{print_min_x} F3000\n"));
    ASSERT_EQ(count(r, "E012"), 1u);
    bool quoted = false;
    for (const auto& d : r.diagnostics)
        quoted = quoted || d.message.find("\"X{print_min_x}") != std::string::npos;
    EXPECT_TRUE(quoted);
}

TEST(LintRules, E013_UnknownCommands) {
    EXPECT_EQ(count(lint_text(framed("M400\nM117 Printing...\nT0\n")), "E013"), 0u);
    EXPECT_EQ(count(lint_text(framed("M999\n")), "E013"), 1u);
    EXPECT_EQ(count(lint_text(framed("G20\n")), "E013"), 1u);
}

TEST(LintRules, E014_Checksums) {
    auto with_checksum = [](const std::string& s, int delta) {
        unsigned x = 0;
        for (char c : s)
            x ^= static_cast<unsigned char>(c);
        return s + "*" + std::to_string((x + static_cast<unsigned>(delta)) & 255) + "\n";
    };
    EXPECT_EQ(count(lint_text(framed(with_checksum("N10 G1 X10 F3000", 0))), "E014"), 0u);
    EXPECT_EQ(count(lint_text(framed(with_checksum("N10 G1 X10 F3000", 1))), "E014"), 1u);
}

TEST(LintRules, E015_UnreadableLines) {
    EXPECT_EQ(count(lint_text(framed("; " + std::string(1000, 'x') + "\n")), "E015"), 0u);
    EXPECT_EQ(count(lint_text(framed("; " + std::string(1 << 20, 'x') + "\n")), "E015"), 1u);
    EXPECT_EQ(count(lint_text(framed(std::string("G1 X1\x01\n"))), "E015"), 1u);
}

TEST(LintRules, E016_NozzleThroughDeposits) {
    std::string strand = "G1 X10 Y10 Z0.5 F3000\nG1 X20 Y10 E0.8 F600\nG1 E-0.8\nG1 Z1.5\n";
    // Crossing it on top (fused contact at 0.5, or lifted at 1.1) is fine.
    EXPECT_EQ(
        count(lint_text(framed(strand + "G1 X15 Y5 F3000\nG1 Z0.5\nG1 E0.8\nG1 Y15 E0.8 F600\n")),
              "E016"),
        0u);
    EXPECT_EQ(
        count(lint_text(framed(strand + "G1 X15 Y5 F3000\nG1 Z0.5\nG1 E0.8\nG1 Y9 E0.4 F600\nG1 "
                                        "Y11 Z1.1 E0.2\nG1 Y15 Z0.5 E0.3\n")),
              "E016"),
        0u);
    // Through it, lower than its top.
    EXPECT_EQ(
        count(lint_text(framed(strand + "G1 X15 Y5 F3000\nG1 Z0.3\nG1 E0.8\nG1 Y15 E0.8 F600\n")),
              "E016"),
        1u);
    // Travel through it.
    EXPECT_EQ(count(lint_text(framed(strand + "G1 X15 Y5 F3000\nG1 Z0.3\nG1 Y15\n")), "E016"), 1u);
}

TEST(LintRules, W001_NearTheColdExtrusionLimit) {
    EXPECT_EQ(count(lint_text(framed("")), "W001"), 0u);
    // Printing at 180 C (MK3S limit 175): reported at the line that set it.
    LintReport r = lint_text("M83\nM109 S180\nG28\nG1 X10 Y10 E1 F600\n" + END);
    ASSERT_EQ(count(r, "W001"), 1u);
    EXPECT_EQ(r.diagnostics[0].line, 2u);
    EXPECT_NE(r.diagnostics[0].message.find("180 C"), std::string::npos);
    // Heating to 178 C to probe, then printing at 215 C: nothing printed near the limit.
    EXPECT_EQ(
        count(lint_text("M83\nM109 S178\nG28\nM109 S215\nG1 X10 Y10 E1 F600\n" + END), "W001"), 0u);
    // A temperature the file's maker chose on purpose is not reported; another one is.
    LintOptions o = mk3s();
    o.deliberate_nozzle_temp_c = 180;
    std::istringstream in("M83\nM109 S180\nG28\nG1 X10 Y10 E1 F600\n" + END);
    EXPECT_EQ(count(lint_stream(in, o), "W001"), 0u);
    std::istringstream in2("M83\nM109 S182\nG28\nG1 X10 Y10 E1 F600\n" + END);
    EXPECT_EQ(count(lint_stream(in2, o), "W001"), 1u);
}

TEST(LintRules, M302LowersTheColdExtrusionLimitOrSwitchesItOff) {
    // Prusa's Buddy profiles: M302 S155 to retract at the 170 C probing temperature.
    EXPECT_EQ(count(lint_text("M83\nM109 S170\nG28\nM302 S155\nG1 E-2 F2400\nM109 S215\n"
                              "G1 X10 Y10 E2 F600\n" +
                              END),
                    "E010"),
              0u);
    EXPECT_EQ(count(lint_text(framed("M302 S0\n")), "E010"), 1u);
    EXPECT_EQ(count(lint_text(framed("M302 P1\n")), "E010"), 1u);
    EXPECT_EQ(count(lint_text(framed("M302\n")), "E010"), 1u);
    // Extruding at 160 C after M302 S155 is allowed by the firmware; at 150 it is not.
    EXPECT_EQ(
        count(lint_text("M83\nG28\nM302 S155\nM109 S160\nG1 X10 Y10 E1 F600\n" + END), "E004"), 0u);
    EXPECT_EQ(
        count(lint_text("M83\nG28\nM302 S155\nM109 S150\nG1 X10 Y10 E1 F600\n" + END), "E004"), 1u);
}

TEST(LintRules, M84WithAxesRestsOnlyThoseMotors) {
    // "M84 E" alone leaves the motors on (W004); "M84 X Y E" as Prusa's MK4 ends does not.
    EXPECT_NE(lint_text(START + "G1 X10 F3000\nM104 S0\nM140 S0\nM84 E\n")
                  .diagnostics.back()
                  .message.find("motors"),
              std::string::npos);
    EXPECT_EQ(count(lint_text(START + "G1 X10 F3000\nM104 S0\nM140 S0\nM84 X Y E\n"), "W004"), 0u);
}

TEST(LintOrigin, ReadsPdwcamsHeaderAndThePrinterCheck) {
    FileOrigin o = read_file_origin("; generated by pdwcam 0.9\n; design: d (d.json)\n"
                                    "; printer: prusa-mk4s; material: pla; process: pdw-paper\n"
                                    "M862.3 P \"MK4S\" ; printer model check\n");
    EXPECT_TRUE(o.pdwcam);
    EXPECT_EQ(o.printer, "prusa-mk4s");
    EXPECT_EQ(o.material, "pla");
    EXPECT_EQ(o.model, "MK4S");
    FileOrigin s =
        read_file_origin("; generated by PrusaSlicer 2.9\nM17\r\nM862.3 P \"XL\" ; x\r\n");
    EXPECT_FALSE(s.pdwcam);
    EXPECT_EQ(s.printer, "");
    EXPECT_EQ(s.model, "XL");
    EXPECT_EQ(presets::PresetLibrary::printer_for_model("XL"), "prusa-xl");
    EXPECT_EQ(presets::PresetLibrary::printer_for_model("MK3S"), "prusa-mk3s");
    EXPECT_EQ(presets::PresetLibrary::printer_for_model("Ender"), "");
}

TEST(LintRules, W002_FeedAboveTheMachineMaxima) {
    EXPECT_EQ(count(lint_text(framed("G1 X100 F12000\nG1 Z5 F720\n")), "W002"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 X100 F20000\n")), "W002"), 1u);
    EXPECT_EQ(count(lint_text(framed("G1 Z5 F2000\n")), "W002"), 1u);
}

TEST(LintRules, W003_CrossSectionOrFlowTooHigh) {
    EXPECT_EQ(count(lint_text(framed("G1 X10 Y10 F3000\nG1 X20 E0.5 F1200\n")), "W003"), 0u);
    EXPECT_EQ(count(lint_text(framed("G1 X10 Y10 F3000\nG1 X20 E5 F600\n")), "W003"), 1u)
        << "1.2 mm^2";
    // 0.2 mm² at 100 mm/s is 20 mm³/s, above PLA's 15.
    EXPECT_EQ(count(lint_text(framed("G1 X10 Y10 F3000\nG1 X110 E8.3 F6000\n")), "W003"), 1u);
}

TEST(LintRules, W004_LeftOnAtTheEnd) {
    EXPECT_EQ(count(lint_text(framed("G1 X10 F3000\n")), "W004"), 0u);
    LintReport r = lint_text(START + "G1 X10 F3000\nM106 S255\n");
    ASSERT_EQ(count(r, "W004"), 1u);
    const std::string& msg = r.diagnostics.back().message;
    for (const char* what : {"nozzle heater", "bed heater", "part fan", "motors"})
        EXPECT_NE(msg.find(what), std::string::npos) << msg;
}

TEST(LintRules, W005_TravelOverPrintWithoutRetractionOrLift) {
    std::string strand = "G1 X10 Y10 Z0.5 F3000\nG1 X20 Y10 E0.8 F600\n";
    EXPECT_EQ(count(lint_text(framed(strand + "G1 E-0.8\nG1 X15 Y5\nG1 Y15\n")), "W005"), 0u);
    EXPECT_EQ(count(lint_text(framed(strand + "G1 Z1\nG1 X15 Y5\nG1 Y15\n")), "W005"), 0u);
    EXPECT_EQ(count(lint_text(framed(strand + "G1 X15 Y5\nG1 Y15\n")), "W005"), 1u);
}

TEST(LintRules, W006_TheNozzlesBodyLandingBesideARaisedStrand) {
    // A strand in the air at nozzle Z 1.3 along X = 20 (round bead of 0.5 mm: its centre 0.55
    // mm above a tip at Z 0.5), then the nozzle lands at Z 0.5 d mm beside it. The MK3S's body
    // (1 mm tip, 37 degree cone) clears the bead while the bead's centre is w/2 from the cone:
    // (d - 0.5 - 0.55 tan 37) cos 37 >= 0.25 - 0.02 (the contact tolerance): d >= 1.2025 mm.
    const std::string raised = "G1 X20 Y0 Z1.3 F3000\nG1 Y20 E1.63 F600\nG1 E-0.8 F2100\n";
    auto landing = [&](double d) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "G1 Z2 F720\nG1 X%.4f Y10 F3000\nG1 Z0.5 F720\n", 20 + d);
        return lint_text(framed(raised + buf));
    };
    for (double d : {0.6, 1.0, 1.18})
        EXPECT_EQ(count(landing(d), "W006"), 1u) << d;
    for (double d : {1.23, 1.5, 3.0})
        EXPECT_EQ(count(landing(d), "W006"), 0u) << d;
    EXPECT_EQ(count(landing(1.0), "E016"), 0u); // the tip itself is clear
    const LintReport r = landing(1.0);
    ASSERT_EQ(count(r, "W006"), 1u);
    EXPECT_NE(r.diagnostics.back().message.find("touches material printed at line"),
              std::string::npos);
    // A more slender nozzle (a 0.6 mm tip, 20 degrees) lands there without touching.
    LintOptions o = mk3s();
    o.printer.nozzle_tip_diameter_mm = 0.6;
    o.printer.nozzle_cone_half_angle_deg = 20;
    char buf[160];
    std::snprintf(buf, sizeof buf, "G1 Z2 F720\nG1 X21 Y10 F3000\nG1 Z0.5 F720\n");
    EXPECT_EQ(count(lint_text(framed(raised + buf), o), "W006"), 0u);
    // Printing next to it at Z 0.5, along it, is the same contact all the way.
    EXPECT_EQ(count(lint_text(framed(raised + "G1 Z2 F720\nG1 X21 Y2 F3000\nG1 Z0.5 F720\n"
                                              "G1 E0.8 F2100\nG1 Y18 E0.66 F600\n")),
                    "W006"),
              2u); // the landing and the extrusion, one finding each
    // Below or level with the nozzle, nothing is touched: a strand on the bed beside another.
    EXPECT_EQ(count(lint_text(framed("G1 X20 Y0 Z0.5 F3000\nG1 Y20 E0.8 F600\nG1 E-0.8\n"
                                     "G1 Z2\nG1 X20.6 Y0 F3000\nG1 Z0.5 F720\nG1 E0.8\n"
                                     "G1 Y20 E0.8 F600\n")),
                    "W006"),
              0u);
}

TEST(NozzleBody, DistanceToTheTipAndTheCone) {
    const NozzleBody b{0.5, std::tan(37 * PI / 180)};
    const double c = std::cos(37 * PI / 180);
    EXPECT_EQ(b.distance(0.3, 0.0), 0.0);                            // on the tip
    EXPECT_EQ(b.distance(0.9, 1.0), 0.0);                            // inside the cone
    EXPECT_NEAR(b.distance(0.2, -0.3), 0.3, 1e-12);                  // under the tip
    EXPECT_NEAR(b.distance(0.9, -0.6), std::hypot(0.4, 0.6), 1e-12); // below the tip's edge
    EXPECT_NEAR(b.distance(2.0, 1.0), (2.0 - 0.5 - std::tan(37 * PI / 180)) * c, 1e-12);
    // clear_radius inverts it: at that radius the bead keeps exactly the clearance.
    const double r = b.clear_radius(0.55, 0.25, 0.05);
    EXPECT_NEAR(b.distance(r, 0.55), 0.30, 1e-9);
    EXPECT_NEAR(r, 0.5 + 0.55 * std::tan(37 * PI / 180) + 0.30 / c, 1e-9);
    EXPECT_EQ(b.clear_radius(-0.5, 0.25, 0.05), 0.0); // wholly below the tip
}

TEST(LintRules, IgnoreAndRuleTable) {
    LintOptions o = mk3s();
    o.ignore.insert("E010");
    EXPECT_EQ(lint_text(framed("M500\n"), o).errors, 0u);
    for (const auto& r : lint_rules())
        EXPECT_EQ(r.id[0] == 'E', r.severity == Severity::Error) << r.id;
}

TEST(LintStats, FilamentTimeAndBoundingBoxes) {
    LintReport r =
        lint_text(framed("G1 X10 Y10 F3000\nG1 X110 Y10 E4 F6000\nG1 E-0.8\nG1 X10 Y20\nG1 E0.8\n"
                         ";TYPE:Perimeter\nG1 X110 E4 F3000\n"));
    EXPECT_NEAR(r.stats.filament_mm, 8.0, 1e-9) << "the unretract makes good the retraction";
    EXPECT_NEAR(r.stats.extrusion_bbox.x_min, 10, 1e-9);
    EXPECT_NEAR(r.stats.extrusion_bbox.x_max, 110, 1e-9);
    EXPECT_GE(r.stats.motion_time_s, r.stats.naive_time_s);
    EXPECT_GT(r.stats.heating_s, 0);
    EXPECT_GT(r.stats.homing_s, 0);
    ASSERT_TRUE(r.stats.by_role.count("Perimeter"));
    EXPECT_EQ(r.stats.by_role.at("Perimeter").moves, 1u);
    EXPECT_NEAR(r.stats.by_role.at("Perimeter").filament_mm, 4.0, 1e-9);
    std::string json = format_lint_json(r, "x.gcode");
    for (const char* key : {"\"errors\"", "\"warnings\"", "\"stats\"", "\"print_time_s\"",
                            "\"filament_mm\"", "\"filament_g\"", "\"bbox\""})
        EXPECT_NE(json.find(key), std::string::npos) << key;
}

TEST(LintStats, ArcsAreFollowed) {
    // A counter-clockwise half circle of radius 10 from (40, 30) around (30, 30).
    LintReport r = lint_text(framed("G1 X40 Y30 F3600\nG3 X20 Y30 I-10 J0 E1.5 F3600\n"));
    EXPECT_EQ(r.errors, 0u);
    EXPECT_NEAR(r.stats.extrusion_bbox.y_max, 40, 0.01);
    EXPECT_NEAR(r.stats.extrusion_bbox.x_min, 20, 1e-6);
    // Counter-clockwise from the bottom of a circle centred at (240, 20): it bulges to X 250.
    LintReport off = lint_text(framed("G1 X240 Y10 F3600\nG3 X240 Y30 I0 J10 E1 F3600\n"));
    EXPECT_EQ(count(off, "E001"), 1u) << "the arc bulges past the bed edge";
    LintReport cw = lint_text(framed("G1 X240 Y10 F3600\nG2 X240 Y30 I0 J10 E1 F3600\n"));
    EXPECT_EQ(count(cw, "E001"), 0u) << "clockwise it bulges towards X 230";
}

// Absolute extrusion (M82, as many slicers write) declares the mode: no E007. Its E values are
// positions, so the filament is their advance, G92 E0 starting it again.
TEST(LintRules, M82DeclaresAbsoluteExtrusion) {
    std::string text = START;
    ASSERT_EQ(text.rfind("M83\n", 0), 0u);
    text.replace(0, 4, "M82\n");
    text += "G92 E0\nG1 X10 Y10 F3000\nG1 X20 Y10 E0.4 F1200\nG1 X30 Y10 E0.8\nG92 E0\n"
            "G1 X40 Y10 E0.4\n" +
            END;
    const LintReport r = lint_text(text);
    EXPECT_EQ(count(r, "E007"), 0u);
    EXPECT_EQ(r.errors, 0u);
    EXPECT_NEAR(r.stats.filament_mm, 1.2, 1e-9);
}

// The radius form of an arc (R; negative: the longer way round) and arcs in relative
// coordinates (G91) are followed as the centre form is.
TEST(LintStats, RadiusFormAndRelativeArcsAreFollowed) {
    // A counter-clockwise half circle from (40, 30) to (20, 30) about (30, 30): up to Y 40.
    for (const std::string arc :
         {"G3 X20 Y30 R10 E1.5 F3600\n", "G91\nG3 X-20 Y0 I-10 J0 E1.5 F3600\nG90\n",
          "G91\nG3 X-20 Y0 R10 E1.5 F3600\nG90\n", "G2 X20 Y30 R-10 E1.5 F3600\n"}) {
        const LintReport r = lint_text(framed("G1 X40 Y30 F3600\n" + arc));
        EXPECT_EQ(r.errors, 0u) << arc;
        const Box2& b = r.stats.extrusion_bbox;
        const bool up = arc.find("G3") != std::string::npos;
        EXPECT_NEAR(b.y_max, up ? 40 : 30, 0.01) << arc;
        EXPECT_NEAR(b.y_min, up ? 30 : 20, 0.01) << arc;
        EXPECT_NEAR(b.x_min, 20, 1e-6) << arc;
        EXPECT_NEAR(b.x_max, 40, 1e-6) << arc;
    }
    // A quarter circle from (40, 30) to (30, 40): by R 10 the short way about (30, 30); by
    // R -10 three quarters about (40, 40), out to X 50 and Y 50.
    const LintReport s = lint_text(framed("G1 X40 Y30 F3600\nG3 X30 Y40 R10 E1 F3600\n"));
    EXPECT_NEAR(s.stats.extrusion_bbox.x_max, 40, 1e-6);
    EXPECT_NEAR(s.stats.extrusion_bbox.y_max, 40, 1e-6);
    const LintReport l = lint_text(framed("G1 X40 Y30 F3600\nG3 X30 Y40 R-10 E3 F3600\n"));
    EXPECT_NEAR(l.stats.extrusion_bbox.x_max, 50, 0.01);
    EXPECT_NEAR(l.stats.extrusion_bbox.y_max, 50, 0.01);
    EXPECT_NEAR(l.stats.extrusion_bbox.y_min, 30, 1e-6);
}

TEST(LintRobustness, JunkTruncatedAndHugeInputsGiveDiagnostics) {
    std::mt19937 rng(7);
    std::string junk(1 << 18, '\0');
    for (char& c : junk)
        c = static_cast<char>(rng());
    LintReport r = lint_text(junk);
    EXPECT_GT(r.errors, 0u);
    LintReport t = lint_text(framed("G1 X10 Y10 F3000\nG1 X20 E0.5").substr(0, START.size() + 20));
    EXPECT_GE(t.stats.lines, 7u);
    LintReport big = lint_text(std::string(1 << 20, 'G'));
    EXPECT_EQ(count(big, "E015"), 1u);
}

namespace {
std::string reference(const std::string& name) {
    return std::string(PDWCAM_SHARED_DIR) + "/reference-gcode/" + name;
}
} // namespace

TEST(LintReference, FilesReadWithoutReaderErrorsAndFindingsArePinned) {
    if (!std::filesystem::exists(reference("SlidingGrid.gcode"))) {
        // Under CI the authors' files must be there: a missing input fails, never skips.
        const char* ci = std::getenv("CI");
        ASSERT_FALSE(ci && std::string(ci) == "true")
            << reference("SlidingGrid.gcode") << " is missing under CI";
        GTEST_SKIP() << "../shared/reference-gcode not found beside the checkout";
    }
    // Checked by hand, see docs/lint.md.
    struct Expect {
        const char* file;
        std::map<std::string, std::uint64_t> counts;
    };
    std::vector<Expect> expected = {
        // W006: landing on the first foot of each of its 400 channels, 1.2 mm beside the slider
        // lifted to Z 1.5, the nozzle's body (MK3S: 1 mm tip, 37 degree cone) reaches 0.11 mm
        // into it (the landing and the leg from there: two findings a channel).
        {"SlidingGrid.gcode",
         {{"W001", 1}, {"E007", 1}, {"E016", 3}, {"W002", 421}, {"W006", 800}}},
        {"FusedGrid.gcode", {{"W001", 1}, {"E007", 1}, {"W002", 1}}},
        {"Type1.gcode", {{"W001", 1}, {"E007", 1}, {"W002", 1}}},
        {"CircleFused.gcode", {{"W001", 1}, {"E007", 1}, {"W002", 2}}},
    };
    for (const auto& e : expected) {
        LintReport r = lint_file(reference(e.file), mk3s());
        for (const char* reader_rule : {"E011", "E012", "E013", "E014", "E015"})
            EXPECT_EQ(count(r, reader_rule), 0u) << e.file << " " << reader_rule;
        EXPECT_EQ(r.count_by_rule, e.counts) << e.file;
        // The planner's time is never below length / feed, and within 20 % of it here.
        EXPECT_GE(r.stats.motion_time_s, r.stats.naive_time_s) << e.file;
        EXPECT_LE(r.stats.motion_time_s, 1.2 * r.stats.naive_time_s) << e.file;
    }
}

TEST(LintOwnOutput, EveryExampleLintsCleanButForThePapersTemperature) {
    for (const auto& f : test::example_files()) {
        CompileResult c = pdw::job::compile(design::load_design(f));
        LintReport r = lint_text(c.gcode.text);
        EXPECT_EQ(r.errors, 0u) << f << "\n" << format_lint_text(r, f, 5);
        // A process that lets the nozzle's body touch sliders (pdw-authors: their channels)
        // is told so, at each channel's first foot (its landing and the leg from there); every
        // other example has no such contact.
        const design::Design d = design::load_design(f);
        const std::uint64_t body = d.presets.process.channel_clear_nozzle_body
                                       ? 0u
                                       : static_cast<std::uint64_t>(2 * c.toolpath.channels.size());
        EXPECT_EQ(count(r, "W006"), body) << f << "\n" << format_lint_text(r, f, 5);
        EXPECT_EQ(r.warnings, 1u + body) << f << "\n" << format_lint_text(r, f, 5);
        EXPECT_EQ(count(r, "W001"), 1u) << f;
        // One time and filament figure: the header's (and the manifest's) are lint's of the
        // whole file; the weave's own filament is the planner's plus nothing, the file's adds
        // the MK3S start G-code's intro line (E9 + E12.5). E is written with 5 decimals:
        // rounding adds up to 5e-6 mm per move.
        EXPECT_DOUBLE_EQ(r.stats.filament_mm, c.gcode.filament_mm) << f;
        EXPECT_DOUBLE_EQ(r.stats.motion_time_s, c.gcode.motion_time_s) << f;
        EXPECT_NEAR(c.gcode.filament_mm, c.toolpath.filament_mm + 21.5,
                    1e-3 + 5e-6 * static_cast<double>(r.stats.moves))
            << f;
        const std::string header =
            "; estimated motion time = " + format_fixed(r.stats.motion_time_s, 1) + " s (";
        EXPECT_NE(c.gcode.text.find(header), std::string::npos) << f << ": " << header;
    }
}

TEST(LintRobustness, HugeArcRadiusIsBounded) {
    // Found by the fuzzer: the chord count of a 4e13 mm arc overflowed an int.
    LintReport r = lint_text(framed("G1 X10 Y10 F3000\nG2 X20 Y10 I41887900000000 J0 E1\n"));
    EXPECT_GT(r.errors, 0u); // the arc leaves the machine
}
