#include "gcode/lint_rules.hpp"

#include <stdexcept>

namespace pdw::gcode {

const std::vector<RuleInfo>& lint_rules() {
    static const std::vector<RuleInfo> rules = {
        {Rule::ExtrusionOutsideBed, "E001", Severity::Error, "extrusion-outside-bed",
         "an extruding move outside the bed (with half the line width)"},
        {Rule::OutsideTravelLimits, "E002", Severity::Error, "outside-travel-limits",
         "a move outside the firmware travel limits (the firmware clamps it silently)"},
        {Rule::AboveMaxHeight, "E003", Severity::Error, "above-max-height",
         "Z above the printer's maximum height"},
        {Rule::ColdExtrusion, "E004", Severity::Error, "cold-extrusion",
         "extrusion before the nozzle was heated and waited for, or below the cold-extrusion "
         "limit"},
        {Rule::TemperatureTooHigh, "E005", Severity::Error, "temperature-too-high",
         "a temperature above the printer's maximum"},
        {Rule::MotionBeforeHoming, "E006", Severity::Error, "motion-before-homing",
         "motion before G28"},
        {Rule::ExtrusionModeUndeclared, "E007", Severity::Error, "extrusion-mode-undeclared",
         "extrusion before M82/M83 declared the E mode"},
        {Rule::ExtrusionTooLong, "E008", Severity::Error, "extrusion-too-long",
         "a single extrusion longer than the firmware accepts"},
        {Rule::PrinterCheckMismatch, "E009", Severity::Error, "printer-check-mismatch",
         "M862.3/M862.1 name another printer or nozzle than the preset"},
        {Rule::ChangesFirmwareSettings, "E010", Severity::Error, "changes-firmware-settings",
         "M500, M502 or M302 change stored firmware settings"},
        {Rule::Malformed, "E011", Severity::Error, "malformed",
         "a malformed or non-finite number, or unparsable syntax"},
        {Rule::UnexpandedPlaceholder, "E012", Severity::Error, "unexpanded-placeholder",
         "an unexpanded template placeholder"},
        {Rule::UnknownCommand, "E013", Severity::Error, "unknown-command",
         "a command the Prusa firmware does not know (or pdwcam does not check)"},
        {Rule::Checksum, "E014", Severity::Error, "checksum", "a wrong or malformed checksum"},
        {Rule::UnreadableLine, "E015", Severity::Error, "unreadable-line",
         "invalid bytes or a line too long to read"},
        {Rule::NozzleThroughDeposit, "E016", Severity::Error, "nozzle-through-deposit",
         "the nozzle passes through material deposited earlier"},
        {Rule::NearColdExtrusion, "W001", Severity::Warning, "near-cold-extrusion",
         "print temperature within 10 C of the cold-extrusion limit"},
        {Rule::FeedAboveMaximum, "W002", Severity::Warning, "feed-above-maximum",
         "feed above the machine maxima (the firmware clamps it)"},
        {Rule::FlowTooHigh, "W003", Severity::Warning, "flow-too-high",
         "extrusion cross-section or volumetric flow above the limits"},
        {Rule::LeftOnAtEnd, "W004", Severity::Warning, "left-on-at-end",
         "heaters, fan or motors left on at the end"},
        {Rule::TravelOverPrint, "W005", Severity::Warning, "travel-over-print",
         "travel over printed strands without retraction or lift"},
        {Rule::NozzleBodyContact, "W006", Severity::Warning, "nozzle-body-contact",
         "the nozzle's body (tip and cone) touches material deposited earlier"},
    };
    return rules;
}

const RuleInfo& rule_info(Rule rule) {
    static const std::vector<const RuleInfo*> by_rule = [] {
        std::vector<const RuleInfo*> v(lint_rules().size(), nullptr);
        for (const RuleInfo& r : lint_rules())
            v.at(static_cast<std::size_t>(r.rule)) = &r;
        for (const RuleInfo* r : v)
            if (!r)
                throw std::logic_error("a lint rule without a row in lint_rules()");
        return v;
    }();
    return *by_rule.at(static_cast<std::size_t>(rule));
}

const RuleInfo* find_rule(std::string_view id_or_name) {
    for (const RuleInfo& r : lint_rules())
        if (id_or_name == r.id || id_or_name == r.name)
            return &r;
    return nullptr;
}

} // namespace pdw::gcode
