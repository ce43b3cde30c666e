// The pixels of some tiles of a frame as one block of bytes: what a rank of a distributed run
// sends rank 0 (docs/distributed.md). Every plane of the frame buffer set, in its order; in a
// plane, tile after tile, row after row, each component as its 4 bytes of storage (float32,
// or uint32 for labels), in this machine's byte order (the ranks of one run share it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/resolve.h"

namespace fbtrace::fb {

/// The bytes pack_tiles() makes of `tiles` of `set`.
std::size_t packed_tile_bytes(const FrameBufferSet& set, std::span<const PixelRect> tiles);

/// Copies the pixels of `tiles` of every plane of `set` to `out` (packed_tile_bytes long).
void pack_tiles(const FrameBufferSet& set, std::span<const PixelRect> tiles, std::uint8_t* out);

/// Puts what pack_tiles() made of `tiles` (of a set planned as `set`) into `set`.
void unpack_tiles(FrameBufferSet& set, std::span<const PixelRect> tiles, const std::uint8_t* in);

}  // namespace fbtrace::fb
