// CATIA PICTURE (`picture`): a registry row that refuses, for want of a published layout.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// The registry row, whose writer always fails: no description of the CATIA PICTURE layout
/// was found (docs/formats-legacy.md).
const FormatDesc& catia_picture_format();
/// Always false with the same reason, so validation refuses `picture` before rendering.
bool catia_picture_fits(int width, int height, fb::DataTypeId type, std::string& why);

}  // namespace fbtrace::output
