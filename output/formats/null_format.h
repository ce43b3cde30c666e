// The `null` format: accepts every type, writes nothing lasting.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// Abandons `sink` (a file sink's temporary file is removed, no file is created); succeeds.
bool write_null(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink);

}  // namespace fbtrace::output
