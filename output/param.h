// Shader parameter values as the scene language writes them: ( "name" value…, … ).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "framebuffers/base/diagnostics.h"

namespace fbtrace::output {

struct Param;

/// One value inside a parameter list.
struct ParamValue {
    enum class Kind { kNumber, kBool, kString, kShaderRef, kInterfaceRef, kArray, kStruct };
    Kind kind = Kind::kNumber;
    double number = 0;
    bool boolean = false;
    std::string text;                  // string, or the referenced shader / interface name
    std::vector<ParamValue> elements;  // array elements
    std::vector<Param> fields;         // struct fields
};

/// "name" followed by its values: `"color" 1 1 1` is one Param with three numbers.
struct Param {
    std::string name;
    std::vector<ParamValue> values;
    SourceLoc loc;
    /// Its one string names a framebuffer block of the camera, which the statement then
    /// targets; a shader that declares no such parameter does not get it.
    bool names_framebuffer = false;
};

/// The parameter's values as numbers if all are numbers (booleans count as 0/1).
std::optional<std::vector<double>> numbers_of(const Param& p);

}  // namespace fbtrace::output
