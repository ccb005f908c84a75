// `pdwcam presets`: the embedded printer, material and process presets.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/output.hpp"
#include "presets/presets.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

namespace pdw::app {

namespace {

struct PresetsArgs {
    std::string show, out, json;
};

int run_presets(const PresetsArgs& a) {
    if (!a.show.empty()) {
        std::string text = presets::PresetLibrary::embedded_text(a.show);
        if (text.empty())
            throw InputError("--show", "",
                             "no embedded preset named \"" + a.show +
                                 "\" (`pdwcam presets` lists them)");
        if (!a.out.empty() && a.out != "-")
            write_file_atomically(a.out, text);
        else
            std::fputs(text.c_str(), stdout);
        return 0;
    }
    if (!a.json.empty()) {
        nlohmann::ordered_json j;
        j["pdwcam_output"] = {{"kind", "presets"}, {"version", OUTPUT_VERSION}};
        nlohmann::ordered_json list = nlohmann::ordered_json::array();
        for (const auto& p : presets::PresetLibrary::list())
            list.push_back({{"kind", p.kind}, {"name", p.name}, {"description", p.description}});
        j["presets"] = list;
        write_file_atomically(a.json, j.dump(2) + "\n");
    }
    std::printf("%-10s %-14s %s\n", "KIND", "NAME", "DESCRIPTION");
    for (const auto& p : presets::PresetLibrary::list())
        std::printf("%-10s %-14s %s\n", p.kind.c_str(), p.name.c_str(), p.description.c_str());
    return 0;
}

} // namespace

Command add_presets(CLI::App& app) {
    auto a = std::make_shared<PresetsArgs>();
    CLI::App* sub =
        app.add_subcommand("presets", "List the embedded printer, material and process presets");
    sub->add_option("--show", a->show,
                    "Print the JSON of one embedded preset (a start for your own preset file)");
    sub->add_option("-o,--output", a->out, "With --show: write it to this file");
    sub->add_option("--json", a->json, "Also write the list as JSON to this file");
    return {sub, [a] { return run_presets(*a); }};
}

} // namespace pdw::app
