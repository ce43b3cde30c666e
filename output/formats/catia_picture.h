// CATIA PICTURE (`picture`): a registry row that refuses, for want of a published layout.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// Always fails: no description of the CATIA PICTURE layout was found (docs/formats-legacy.md).
bool write_catia_picture(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink);

}  // namespace fbtrace::output
