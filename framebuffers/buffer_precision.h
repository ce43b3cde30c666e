// Frame buffer precision as mental ray keeps it (SPEC.md §1): an 8- or 16-bit buffer holds
// clamped, quantized values, and output shaders see exactly those.
#pragma once

#include <optional>

#include "framebuffers/convert.h"
#include "framebuffers/frame_buffer_set.h"

namespace fbtrace::fb {

/// The data type a plane is held in: rgba, rgba_16 or rgba_h for the RGBA buffer by its
/// planned precision; a colour or alpha user buffer's declared 8-bit, 16-bit or half type.
/// nullopt for planes held as floats (z, n, m, coverage, labels, `_fp` types, rgbe, vta,
/// vts and bit user buffers).
std::optional<DataTypeId> held_type(const Plane& plane, const UserBufferDecls& user);

/// Rounds every value of `plane` to what its held type stores (held_type): colour clipped as
/// `options.colorclip` and `desaturate` say, on the premultiplied values, then quantized to
/// 1/255, 1/65535 or half float. No gamma, dither or unpremultiplying: those belong to the
/// conversion to a file. A plane held as floats is left as it is. Converting the result to
/// its held type again gives the same values.
void hold_precision(Plane& plane, int width, int height, const UserBufferDecls& user,
                    const ConvertOptions& options);

}  // namespace fbtrace::fb
