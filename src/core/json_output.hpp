#pragma once
// For the writers of pdwcam's JSON outputs (core/output.hpp): the document as written.
#include <nlohmann/json.hpp>

namespace pdw {

/// -0.0 becomes 0 everywhere in `j` (a reaction of -1e-12 N rounded, a coordinate on an axis):
/// readers comparing text, and the schemas' tests, see one zero.
template <class Json> void scrub_negative_zero(Json& j) {
    if (j.is_number_float()) {
        if (j.template get<double>() == 0.0)
            j = 0.0;
    } else if (j.is_structured()) {
        for (auto& v : j)
            scrub_negative_zero(v);
    }
}

} // namespace pdw
