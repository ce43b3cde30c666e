// Shader parameter values as the scene language writes them.
#include "output/param.h"

namespace fbtrace::output {

std::optional<std::vector<double>> numbers_of(const Param& p) {
    std::vector<double> out;
    for (const ParamValue& v : p.values) {
        if (v.kind == ParamValue::Kind::kNumber)
            out.push_back(v.number);
        else if (v.kind == ParamValue::Kind::kBool)
            out.push_back(v.boolean ? 1.0 : 0.0);
        else
            return std::nullopt;
    }
    return out;
}

}  // namespace fbtrace::output
