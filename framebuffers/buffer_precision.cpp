// Frame buffer precision: 8- and 16-bit buffers hold clamped, quantized values.
#include "framebuffers/buffer_precision.h"

#include <string>

namespace fbtrace::fb {

std::optional<DataTypeId> held_type(const Plane& plane, const UserBufferDecls& user) {
    if (plane.integer) return std::nullopt;
    if (plane.buffer == BufferId::kRgba) {
        switch (plane.precision) {
            case Precision::k8:
                return DataTypeId::kRgba;
            case Precision::k16:
                return DataTypeId::kRgba16;
            case Precision::kHalf:
                return DataTypeId::kRgbaH;
            case Precision::kFloat:
                return std::nullopt;
        }
    }
    if (!is_user_buffer(plane.buffer)) return std::nullopt;
    const DataTypeDesc& d =
        data_type(user[static_cast<std::size_t>(user_index(plane.buffer))].type);
    const bool colour = d.semantic == Semantic::kColorAlpha || d.semantic == Semantic::kColor ||
                        d.semantic == Semantic::kAlpha;
    if (!colour || d.components != plane.components) return std::nullopt;
    if (d.component == ComponentType::kFloat) return std::nullopt;
    return d.id;
}

void hold_precision(Plane& plane, int width, int height, const UserBufferDecls& user,
                    const ConvertOptions& options) {
    const std::optional<DataTypeId> type = held_type(plane, user);
    if (!type) return;
    ConvertOptions held = options;  // the buffer keeps premultiplied colour, without gamma
    held.premultiply = true;
    held.gamma = 1.0f;
    held.dither = false;
    std::string error;
    const std::optional<TypedImage> image = convert(plane, width, height, *type, held, error);
    if (!image) return;  // held_type only names types every such plane converts to
    const ComponentType ct = image->component();
    const float max = ct == ComponentType::kU8 ? 255.0f : 65535.0f;
    const int components = plane.components;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < components; ++c) {
                const std::size_t i = plane.index(width, x, y) + static_cast<std::size_t>(c);
                plane.values[i] = ct == ComponentType::kHalf
                                      ? image->float_at(x, y, c)
                                      : static_cast<float>(image->uint_at(x, y, c)) / max;
            }
}

}  // namespace fbtrace::fb
