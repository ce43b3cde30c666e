// What the executables and libfbtrace_oiio.so both compile (each its own copy): the file
// signatures of the OpenImageIO-backed formats and EXR's channel naming, which need no
// OpenImageIO. The executables sniff and name channels without loading the module; the module
// names the channels it writes and checks signatures the same way.
#pragma once

#include <string>
#include <vector>

#include "framebuffers/buffer_kind.h"
#include "framebuffers/data_type.h"
#include "framebuffers/plan.h"

namespace fbtrace::output::exr_naming {

/// The channel prefix of a layer: the buffer-kind table's, or a user buffer's content name.
std::string prefix_of(fb::BufferId buffer, fb::UserContent content);

/// Channel suffixes of a type: colour R G B (A) (rgbe's bytes too), vectors X Y Z, main alpha
/// A; scalars otherwise take the prefix alone ("").
std::vector<std::string> suffixes(fb::DataTypeId type, bool main_colour_buffer);

/// "prefix.suffix", or whichever of them is not empty.
std::string join(const std::string& prefix, const std::string& suffix);

/// "RGBA", "A", "Z", "N", "albedo": the layer's metadata key after "fbtrace/".
std::string label_of(const std::string& prefix, const std::vector<std::string>& suffixes);

}  // namespace fbtrace::output::exr_naming
