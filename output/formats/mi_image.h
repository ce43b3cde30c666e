// The mental images image formats (ct, st, vt, wt, zt, nt, mt, tt, bit, ht) for the registry.
#pragma once

#include "output/formats/format.h"

namespace fbtrace::output {

/// The largest width or height a mental images header holds (an unsigned short).
inline constexpr int kMiMaxDimension = 65535;

/// The registry rows, one a keyword; each writes the magic number of the image's type.
const FormatDesc& ct_format();
const FormatDesc& st_format();
const FormatDesc& vt_format();
const FormatDesc& wt_format();
const FormatDesc& zt_format();
const FormatDesc& nt_format();
const FormatDesc& mt_format();
const FormatDesc& tt_format();
const FormatDesc& bit_format();
const FormatDesc& ht_format();

}  // namespace fbtrace::output
