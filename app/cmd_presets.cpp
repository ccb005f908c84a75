// `pdwcam presets`: the embedded printer, material and process presets.
#include "commands.hpp"
#include "core/error.hpp"
#include "presets/presets.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

namespace pdw::app {

namespace {

int run_presets(const std::string& show) {
    if (!show.empty()) {
        std::string text = presets::PresetLibrary::embedded_text(show);
        if (text.empty())
            throw InputError("--show", "",
                             "no embedded preset named \"" + show +
                                 "\" (`pdwcam presets` lists them)");
        std::fputs(text.c_str(), stdout);
        return 0;
    }
    std::printf("%-10s %-14s %s\n", "KIND", "NAME", "DESCRIPTION");
    for (const auto& p : presets::PresetLibrary::list())
        std::printf("%-10s %-14s %s\n", p.kind.c_str(), p.name.c_str(), p.description.c_str());
    return 0;
}

} // namespace

Command add_presets(CLI::App& app) {
    auto show = std::make_shared<std::string>();
    CLI::App* sub =
        app.add_subcommand("presets", "List the embedded printer, material and process presets");
    sub->add_option("--show", *show,
                    "Print the JSON of one embedded preset (a start for your own preset file)");
    return {sub, [show] { return run_presets(*show); }};
}

} // namespace pdw::app
