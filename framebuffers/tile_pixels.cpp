// Packing tiles' pixels for the ranks of a distributed run.
#include "framebuffers/tile_pixels.h"

#include <cstring>

namespace fbtrace::fb {
namespace {

// Calls `row(first value, count)` for every row of every tile of `plane`, in packing order.
template <class Plane, class Row>
void for_each_tile_row(Plane& plane, int width, std::span<const PixelRect> tiles, Row row) {
    const auto components = static_cast<std::size_t>(plane.components);
    for (const PixelRect& t : tiles)
        for (int y = t.y0; y < t.y1; ++y)
            row(plane.index(width, t.x0, y), static_cast<std::size_t>(t.width()) * components);
}

// The plane's storage: 4 bytes per component either way.
std::uint8_t* storage(Plane& p) {
    return p.integer ? reinterpret_cast<std::uint8_t*>(p.labels.data())
                     : reinterpret_cast<std::uint8_t*>(p.values.data());
}

const std::uint8_t* storage(const Plane& p) {
    return p.integer ? reinterpret_cast<const std::uint8_t*>(p.labels.data())
                     : reinterpret_cast<const std::uint8_t*>(p.values.data());
}

static_assert(sizeof(float) == 4 && sizeof(std::uint32_t) == 4);

}  // namespace

std::size_t packed_tile_bytes(const FrameBufferSet& set, std::span<const PixelRect> tiles) {
    std::size_t pixels = 0;
    for (const PixelRect& t : tiles)
        pixels += static_cast<std::size_t>(t.width()) * static_cast<std::size_t>(t.height());
    std::size_t bytes = 0;
    for (const Plane& p : set.planes())
        bytes += pixels * static_cast<std::size_t>(p.components) * 4;
    return bytes;
}

void pack_tiles(const FrameBufferSet& set, std::span<const PixelRect> tiles, std::uint8_t* out) {
    for (const Plane& p : set.planes()) {
        const std::uint8_t* from = storage(p);
        for_each_tile_row(p, set.width(), tiles, [&](std::size_t first, std::size_t count) {
            std::memcpy(out, from + first * 4, count * 4);
            out += count * 4;
        });
    }
}

void unpack_tiles(FrameBufferSet& set, std::span<const PixelRect> tiles, const std::uint8_t* in) {
    for (Plane& p : set.planes()) {
        std::uint8_t* to = storage(p);
        for_each_tile_row(p, set.width(), tiles, [&](std::size_t first, std::size_t count) {
            std::memcpy(to + first * 4, in, count * 4);
            in += count * 4;
        });
    }
}

}  // namespace fbtrace::fb
