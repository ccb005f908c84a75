#pragma once
// The repository's example designs, for tests (header-only: every test that reads one links
// the design module anyway).

#include "design/design.hpp"

#include <string>

namespace pdw::test {

/// examples/<name> of the source tree, read and checked as the CLI reads it.
inline design::Design load_example(const std::string& name) {
    return design::load_design(std::string(PDWCAM_SOURCE_DIR) + "/examples/" + name);
}

} // namespace pdw::test
