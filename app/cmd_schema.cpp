// `pdwcam schema [design|preset|sweep|output KIND]`: the JSON Schemas, from the binary.
#include "commands.hpp"
#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "embedded_schemas.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

namespace pdw::app {

namespace {

struct SchemaArgs {
    std::vector<std::string> what;
    std::string out;
};

std::string known_list() {
    std::string s;
    for (const auto& f : embedded_schema_files()) {
        std::string n(f.name);
        if (n.rfind("output-", 0) == 0)
            n = "output " + n.substr(7);
        s += (s.empty() ? "" : ", ") + n;
    }
    return s;
}

int run_schema(const SchemaArgs& a) {
    if (a.what.empty()) {
        std::printf("The JSON Schemas pdwcam follows (`pdwcam schema NAME` prints one):\n");
        for (const auto& f : embedded_schema_files()) {
            std::string n(f.name);
            std::printf("  %s\n",
                        n.rfind("output-", 0) == 0 ? ("output " + n.substr(7)).c_str() : n.c_str());
        }
        return 0;
    }
    std::string key = a.what[0];
    if (key == "output") {
        if (a.what.size() != 2)
            throw InputError("schema", "",
                             "`pdwcam schema output KIND` needs the kind of output (" +
                                 known_list() + ")");
        key = "output-" + a.what[1];
    } else if (a.what.size() != 1) {
        throw InputError("schema", "", "one schema at a time (" + known_list() + ")");
    }
    for (const auto& f : embedded_schema_files())
        if (f.name == key) {
            if (a.out.empty() || a.out == "-")
                std::fwrite(f.text.data(), 1, f.text.size(), stdout);
            else
                write_file_atomically(a.out, std::string(f.text));
            return 0;
        }
    throw InputError("schema", "", "no schema \"" + key + "\" (there are: " + known_list() + ")");
}

} // namespace

Command add_schema(CLI::App& app) {
    auto a = std::make_shared<SchemaArgs>();
    CLI::App* sub = app.add_subcommand(
        "schema", "Print the JSON Schema of design, preset or sweep files, or of an output");
    sub->add_option("name", a->what,
                    "design, preset, sweep, or output KIND (lint, preview, simulation, crossings, "
                    "batch-manifest); none: list them");
    sub->add_option("-o,--output", a->out, "Write it to this file (default: standard output)");
    return {sub, [a] { return run_schema(*a); }};
}

} // namespace pdw::app
