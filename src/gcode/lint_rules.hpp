#pragma once
// The lint rules in one place: an enum for the code, one table (rule_table() in lint_rules.cpp)
// for the stable id, severity, name and description. A new rule is an enum value here, a row
// there, and the check that reports it.

#include <string_view>
#include <vector>

namespace pdw::gcode {

enum class Severity { Error, Warning };

enum class Rule {
    ExtrusionOutsideBed,     ///< E001
    OutsideTravelLimits,     ///< E002
    AboveMaxHeight,          ///< E003
    ColdExtrusion,           ///< E004
    TemperatureTooHigh,      ///< E005
    MotionBeforeHoming,      ///< E006
    ExtrusionModeUndeclared, ///< E007
    ExtrusionTooLong,        ///< E008
    PrinterCheckMismatch,    ///< E009
    ChangesFirmwareSettings, ///< E010
    Malformed,               ///< E011
    UnexpandedPlaceholder,   ///< E012
    UnknownCommand,          ///< E013
    Checksum,                ///< E014
    UnreadableLine,          ///< E015
    NozzleThroughDeposit,    ///< E016
    NearColdExtrusion,       ///< W001
    FeedAboveMaximum,        ///< W002
    FlowTooHigh,             ///< W003
    LeftOnAtEnd,             ///< W004
    TravelOverPrint,         ///< W005
    NozzleBodyContact,       ///< W006
};

struct RuleInfo {
    Rule rule;
    const char* id; ///< stable, e.g. "E002" (files, --ignore, JSON reports)
    Severity severity;
    const char* name; ///< e.g. "outside-travel-limits" (also accepted by --ignore)
    const char* description;
};

/// Every rule, in id order.
const std::vector<RuleInfo>& lint_rules();
const RuleInfo& rule_info(Rule rule);
/// A rule by id ("E002") or name ("outside-travel-limits"); nullptr if there is none.
const RuleInfo* find_rule(std::string_view id_or_name);

} // namespace pdw::gcode
