// What every subcommand shares on the command line: `--version`, examples in `--help`, and
// "did you mean" for a mistyped command.
#include "commands.hpp"
#include "core/text.hpp"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <map>

namespace pdw::app {

namespace {

/// Examples shown under each command's options.
const std::map<std::string, std::string>& examples() {
    static const std::map<std::string, std::string> m = {
        {"compile", "Examples:\n"
                    "  pdwcam compile examples/grid-sliding-20x20.json -o grid.gcode\n"
                    "  pdwcam compile design.json --printer prusa-mk4s -o part.gcode\n"
                    "  pdwcam compile design.json --printer my-printer.ini --no-validate\n"
                    "  pdwcam compile design.json -o - | pdwcam lint -"},
        {"show", "Examples:\n"
                 "  pdwcam show examples/circles-sliding.json -o circles.svg\n"
                 "  pdwcam show design.json --toolpath -o toolpath.svg\n"
                 "  pdwcam show prints/fig4-plate1.gcode -o plate.svg"},
        {"simulate",
         "Examples:\n"
         "  pdwcam simulate examples/diagonal-pull-fused-8x8.json --svg pull.svg\n"
         "  pdwcam simulate design.json --model 3d --json result.json --vtp result.vtp"},
        {"preview", "Examples:\n"
                    "  pdwcam preview examples/squares-type2.json\n"
                    "  pdwcam preview examples/circles-sliding.json --strain 0.1 --svg e.svg\n"
                    "  pdwcam preview design.json --directions 12 --json cell.json"},
        {"presets", "Examples:\n"
                    "  pdwcam presets\n"
                    "  pdwcam presets --show prusa-mk4s > my-printer.json"},
        {"lint", "Examples:\n"
                 "  pdwcam lint part.gcode\n"
                 "  pdwcam lint slicer-output.gcode --printer prusa-coreone --max-warnings 0\n"
                 "  pdwcam lint part.gcode --json report.json --ignore W005\n"
                 "  pdwcam lint --rules"},
        {"batch", "Examples:\n"
                  "  pdwcam batch examples/sweeps/fig4-all-cells.json -o prints/ --plates -j 2\n"
                  "  pdwcam batch sweep.json -o prints/ --shard 1/4 --resume"},
        {"schema", "Examples:\n"
                   "  pdwcam schema design > design.schema.json\n"
                   "  pdwcam schema output lint -o lint.schema.json\n"
                   "  pdwcam schema"},
        {"inverse",
         "Examples:\n"
         "  pdwcam inverse examples/inverse/stiff-strands-soft-diagonal.json -o best.json\n"
         "  pdwcam inverse target.json -o best.json --gcode best.gcode --top 10 "
         "--json ranked.json --svg polar.svg\n"
         "  pdwcam inverse target.json --shard 2/8 --json shard2.json\n"
         "  pdwcam inverse target.json --merge shard*.json -o best.json"},
        {"report", "Examples:\n"
                   "  pdwcam report examples/circles-sliding.json -o circles.html\n"
                   "  pdwcam report design.json --strain 0.1 --gcode part.gcode\n"
                   "  pdwcam design.json -o part.gcode --report part.html"},
        {"batch-merge", "Examples:\n"
                        "  pdwcam batch-merge prints/shard-*/manifest.json -o prints/"},
    };
    return m;
}

} // namespace

void finish_command_line(CLI::App& app, const std::vector<Command>& commands) {
    for (const Command& c : commands) {
        c.sub->set_version_flag("--version", std::string("pdwcam ") + PDWCAM_VERSION);
        auto it = examples().find(c.sub->get_name());
        if (it != examples().end())
            c.sub->footer(it->second);
    }
    app.footer("`pdwcam help COMMAND` (or `pdwcam COMMAND --help`) explains one command.");
}

std::string unknown_command(const CLI::App& app, const std::string& arg) {
    if (arg.empty() || arg[0] == '-' || arg.find('.') != std::string::npos ||
        arg.find('/') != std::string::npos)
        return "";
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands({}))
        names.push_back(sub->get_name());
    for (const std::string& n : names)
        if (n == arg)
            return "";
    std::error_code ec;
    if (std::filesystem::exists(arg, ec))
        return ""; // a design file without an extension
    const std::string near = nearest_word(arg, names);
    std::string list;
    for (const std::string& n : names)
        list += (list.empty() ? "" : ", ") + n;
    return "unknown command \"" + arg + "\"" +
           (near.empty() ? "" : "; did you mean \"" + near + "\"?") + " (commands: " + list +
           "; a design file ends in .json)";
}

} // namespace pdw::app
