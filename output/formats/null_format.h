// The `null` format: accepts every type, writes nothing lasting.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// The registry row: its writer abandons the sink (a file sink's temporary file is removed, no
/// file is created) and succeeds.
const FormatDesc& null_format();

}  // namespace fbtrace::output
