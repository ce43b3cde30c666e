// Maya IFF (`iff`: rgb, rgba, rgb_16, rgba_16, rgbe; with a depth beside the colour, "+rgba,z"),
// tiled and run-length coded, and a reader of colour and depth.
//
// Format reference: Autodesk, "Maya Image File Format — IFF" (Maya developer documentation:
// IFF-85 with 4-byte alignment, the CIMG form, TBHD, tiled TBMP); layout facts in FORMATS.md
// "Maya IFF". Big-endian; every chunk is an id, a u32 size and the data padded to 4 bytes. The
// depth map ("can optionally contain a 32-bit floating point depth map", Maya's overview) is
// one ZBUF chunk per tile in the TBMP form, with TBHD flag 4 (readers find a tile's chunks by
// their coordinates, in any order); its values, per the
// Alias|Wavefront knowledge base that Maya's camera depth follows, are −1/z of the eye-space
// z (negative in front of the camera), i.e. 1/depth for our positive depth, 0 for no hit.
//
//   chunk                  offset in data  size  field            value written
//   FOR4 … CIMG            (the whole file: a form of type CIMG)
//     TBHD (24 bytes)      0               4     width
//                          4               4     height
//                          8               2     prnum            1
//                          10              2     prden            1
//                          12              4     flags            1 (RGB) | 2 (alpha); 4 (Z)
//                          16              2     bytes            0 (8-bit) or 1 (16-bit)
//                          18              2     tiles            number of RGBA chunks
//                          20              4     compression      1 (RLE; 0 is read too)
//     FOR4 … TBMP          (the tiles)
//       RGBA               0               8     x1, y1, x2, y2   u16, inclusive, y from the bottom
//                          8               ...   the tile's data
//       ZBUF (with flag 4) 0               8     x1, y1, x2, y2   one per tile, after all RGBA
//                          8               ...   the tile's depths: 32-bit floats, 1/depth or 0
//
// Tiles are 64 x 64 pixels (smaller at the right and top edges), written from the bottom row of
// tiles up, left to right. Run-length tile data: one plane per channel byte, planes in reverse
// channel order (A, B, G, R); for 16-bit all high-byte planes first, then the low bytes. Each
// plane lists the tile's pixels row by row from its bottom row, run-length coded as a whole:
// a header byte h, count (h & 0x7F) + 1; high bit set: one byte repeated count times; clear:
// count bytes as they are. A tile whose coding is not smaller than its raw size is stored raw
// (readers tell them apart by the size): pixels in the same order, each A, B, G, R (reverse
// order), 16-bit values high byte first. ZBUF data is coded the same way as one channel of four
// bytes: four planes, the floats' most significant bytes first; raw, each float big-endian.
// RGBE's four bytes are stored as R, G, B, A (8-bit rgba), untouched.
#include "output/formats/maya_iff.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <vector>

#include "output/formats/format_io.h"
#include "output/formats/rle.h"

namespace fbtrace::output {
namespace {

using fb::DataTypeId;

constexpr int kTile = 64;
constexpr std::size_t kMaxPacket = 128;
constexpr std::uint32_t kFlagRgb = 1, kFlagAlpha = 2, kFlagZ = 4;
constexpr std::size_t kTbhdSize = 24;

/// How a tile's pixels are stored: channels and bytes per channel (1 or 2 for colour, 4 for
/// the depth floats).
struct Layout {
    int channels;
    int bytes;

    /// Plane `p` of the run-length data: the component it belongs to and its bit shift (the
    /// most significant bytes of every channel first).
    std::pair<int, int> plane(int p) const {
        const int c = channels - 1 - p % channels;
        return {c, 8 * (bytes - 1 - p / channels)};
    }
    int planes() const { return channels * bytes; }
};

constexpr Layout kDepthLayout{1, 4};

/// A tile's rectangle, inclusive, y from the bottom.
struct Tile {
    int x1, y1, x2, y2;
    std::size_t pixels() const {
        return static_cast<std::size_t>(x2 - x1 + 1) * static_cast<std::size_t>(y2 - y1 + 1);
    }
};

/// `n` rounded up to a multiple of 4 (IFF chunks are padded to 4 bytes).
std::size_t padded4(std::size_t n) {
    return (n + 3) & ~std::size_t{3};
}

/// Pixels [0, w) of `row`, `C` bytes each, into the planes at `to`, `stride` bytes apart, in
/// reverse channel order: byte c of pixel x to to[(C − 1 − c) × stride + x].
template <std::size_t C>
void split_row(const std::uint8_t* row, std::size_t w, std::uint8_t* to, std::size_t stride) {
    for (std::size_t x = 0; x < w; ++x)
        for (std::size_t c = 0; c < C; ++c)
            to[(C - 1 - c) * stride + x] = row[x * C + c];
}

/// The inverse of split_row for whole tiles: `n` pixels of `C` planes `stride` apart at
/// `from`, pixel by pixel (planes in the order they are stored) into `to`.
template <std::size_t C>
void join_planes(const std::uint8_t* from, std::size_t n, std::size_t stride, std::uint8_t* to) {
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < C; ++c)
            to[i * C + c] = from[c * stride + i];
}

/// The tile's planes, each its pixels row by row from the tile's bottom row, plane p at
/// p × pixels (Layout::plane), into `planes`.
void gather_planes(const fb::TypedImage& image, const Layout& l, const Tile& t,
                   std::vector<std::uint8_t>& planes) {
    const std::size_t n = t.pixels();
    const std::size_t tw = static_cast<std::size_t>(t.x2 - t.x1 + 1);
    planes.resize(n * static_cast<std::size_t>(l.planes()));
    // Channel c's byte of shift 8 j is plane (bytes − 1 − j) × channels + channels − 1 − c.
    const auto plane = [&](int c, int j) {
        return planes.data() +
               static_cast<std::size_t>((l.bytes - 1 - j) * l.channels + l.channels - 1 - c) * n;
    };
    if (l.bytes == 1 && (l.channels == 3 || l.channels == 4)) {
        // 8-bit RGB(A), the common case: each row split into its planes in one pass.
        for (int y = t.y1; y <= t.y2; ++y) {
            const std::size_t at = static_cast<std::size_t>(y - t.y1) * tw;
            const std::uint8_t* const row = image.bytes.data() + image.value_index(t.x1, y, 0);
            if (l.channels == 3)
                split_row<3>(row, tw, planes.data() + at, n);
            else
                split_row<4>(row, tw, planes.data() + at, n);
        }
        return;
    }
    std::uint32_t row[kTile];
    for (int c = 0; c < l.channels; ++c)
        for (int y = t.y1; y <= t.y2; ++y) {
            const std::size_t at = static_cast<std::size_t>(y - t.y1) * tw;
            if (l.bytes == 1) {
                gather_channel(image, y, c, t.x1, tw, plane(c, 0) + at);
                continue;
            }
            gather_channel(image, y, c, t.x1, tw, row);
            for (int j = 0; j < l.bytes; ++j) {
                std::uint8_t* const to = plane(c, j) + at;
                const int shift = 8 * j;
                for (std::size_t x = 0; x < tw; ++x)
                    to[x] = static_cast<std::uint8_t>(row[x] >> shift);
            }
        }
}

/// The size of plane `v` of `n` bytes run-length coded.
std::size_t coded_size(const std::uint8_t* v, std::size_t n) {
    std::size_t size = 0;
    for_each_rle_packet(v, n, kMaxPacket, kMaxPacket,
                        [&](const RlePacket& k) { size += 1 + (k.run ? 1 : k.length); });
    return size;
}

/// Codes plane `v` of `n` bytes into `to` (room for coded_size()); the end of the code.
std::uint8_t* code_plane(const std::uint8_t* v, std::size_t n, std::uint8_t* to) {
    for_each_rle_packet(v, n, kMaxPacket, kMaxPacket, [&](const RlePacket& k) {
        *to++ = static_cast<std::uint8_t>((k.run ? 0x80u : 0u) | (k.length - 1));
        if (k.run) {
            *to++ = v[k.start];
            return;
        }
        std::memcpy(to, v + k.start, k.length);
        to += k.length;
    });
    return to;
}

/// The data of one RGBA chunk: coordinates, then run-length planes or, where their code is
/// not smaller, the raw pixels. The planes' sizes are counted first (no bytes are copied for
/// a tile that ends up raw).
void encode_tile(const fb::TypedImage& image, const Layout& l, const Tile& t,
                 std::vector<std::uint8_t>& planes, std::vector<std::uint8_t>& out) {
    gather_planes(image, l, t, planes);
    const std::size_t n = t.pixels();
    const std::size_t count = static_cast<std::size_t>(l.planes());
    const std::size_t raw = n * count;
    std::size_t coded = 0;
    for (std::size_t p = 0; p < count && coded < raw; ++p)
        coded += coded_size(planes.data() + p * n, n);
    const bool rle = coded < raw;
    out.resize(8 + (rle ? coded : raw));
    std::uint8_t* to = out.data();
    for (int v : {t.x1, t.y1, t.x2, t.y2}) {
        *to++ = static_cast<std::uint8_t>(v >> 8);
        *to++ = static_cast<std::uint8_t>(v);
    }
    if (rle) {
        for (std::size_t p = 0; p < count; ++p)
            to = code_plane(planes.data() + p * n, n, to);
        return;
    }
    // Raw: each pixel's channels in reverse order, each value's bytes high first, which is
    // plane (bytes − 1 − j) × channels + c' for channel c' of the reverse order and byte j.
    const std::uint8_t* const from = planes.data();
    if (count == 3) return join_planes<3>(from, n, n, to);
    if (count == 4) return join_planes<4>(from, n, n, to);
    const std::size_t channels = static_cast<std::size_t>(l.channels);
    const std::size_t bytes = static_cast<std::size_t>(l.bytes);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < channels; ++c)
            for (std::size_t j = 0; j < bytes; ++j)
                *to++ = from[(j * channels + c) * n + i];
}

/// Stores byte `v` of plane `p` at pixel `i` of tile `t` (row by row from its bottom row).
void store_plane_byte(fb::TypedImage& image, const Layout& l, const Tile& t, int p, std::size_t i,
                      std::uint8_t v) {
    const auto [c, shift] = l.plane(p);
    const int tw = t.x2 - t.x1 + 1;
    const int x = t.x1 + static_cast<int>(i % static_cast<std::size_t>(tw));
    const int y = t.y1 + static_cast<int>(i / static_cast<std::size_t>(tw));
    const std::uint32_t old = image.uint_at(x, y, c);
    const std::uint32_t mask = 0xffu << shift;
    image.set_uint(x, y, c, (old & ~mask) | static_cast<std::uint32_t>(v) << shift);
}

/// Decodes the data of one RGBA or ZBUF chunk (`what`: "tile", "depth tile"), bytes [at, end).
bool decode_tile(const ByteReader& in, std::size_t at, std::size_t end, const Layout& l,
                 bool compressed, const Tile& t, const char* what, int index,
                 fb::TypedImage& image) {
    const std::size_t n = t.pixels();
    const std::size_t raw = n * static_cast<std::size_t>(l.planes());
    if (!compressed) {
        if (end - at < raw)
            return in.fail(at, cat(what, " ", index, " holds ", end - at, " bytes, its ", n,
                                   " raw pixels need ", raw));
        const int tw = t.x2 - t.x1 + 1;
        for (std::size_t i = 0; i < n; ++i)
            for (int c = l.channels - 1; c >= 0; --c) {
                const int x = t.x1 + static_cast<int>(i % static_cast<std::size_t>(tw));
                const int y = t.y1 + static_cast<int>(i / static_cast<std::size_t>(tw));
                std::uint32_t v = 0;
                for (int k = 0; k < l.bytes; ++k)
                    v = v << 8 | in.u8(at++);
                image.set_uint(x, y, c, v);
            }
        return true;
    }
    for (int p = 0; p < l.planes(); ++p)
        for (std::size_t i = 0; i < n;) {
            if (at >= end)
                return in.fail(at, cat(what, " ", index, " ends in plane ", p, " after ", i, " of ",
                                       n, " pixels"));
            const std::uint8_t h = in.u8(at++);
            const std::size_t count = (h & 0x7fu) + 1u;
            const bool run = (h & 0x80u) != 0;
            if (count > n - i)
                return in.fail(at - 1, cat(what, " ", index, " plane ", p, ": a packet of ", count,
                                           " bytes at pixel ", i, " passes the tile's ", n));
            const std::size_t data = run ? 1 : count;
            if (data > end - at)
                return in.fail(at, cat(what, " ", index, " plane ", p, ": a packet needs ", data,
                                       " bytes, the chunk has ", end - at, " left"));
            for (std::size_t k = 0; k < count; ++k, ++i)
                store_plane_byte(image, l, t, p, i, in.u8(run ? at : at + k));
            at += data;
        }
    return true;
}

/// Where one tile's data lies in the file, and how it is stored.
struct TileChunk {
    Tile tile;
    std::size_t data, end;
    bool compressed;
};

/// The header fields the reader needs.
struct Header {
    int width = 0, height = 0;
    Layout layout{0, 0};
    std::uint32_t tiles = 0;
    bool rle = false;
    bool depth = false;  // flag 4: a ZBUF chunk per tile
};

std::optional<Header> read_tbhd(const ByteReader& in, std::size_t at, std::size_t size) {
    if (size < kTbhdSize) return in.fail(at, cat("TBHD of ", size, " bytes, it needs 24"));
    Header h;
    const std::uint32_t width = in.u32_be(at), height = in.u32_be(at + 4);
    const std::uint32_t flags = in.u32_be(at + 12);
    const int bytes = in.u16_be(at + 16);
    const std::uint32_t compression = in.u32_be(at + 20);
    if ((flags & kFlagRgb) == 0)
        return in.fail(at + 12, cat("flags ", flags,
                                    " name no RGB channels (only RGB images "
                                    "are read)"));
    if (bytes > 1) return in.fail(at + 16, cat("unknown channel size ", bytes, " (0 or 1)"));
    if (compression > 1)
        return in.fail(at + 20, cat("compression ", compression,
                                    " (QRL, QR4) is not supported (0 none, 1 RLE)"));
    h.layout = Layout{(flags & kFlagAlpha) ? 4 : 3, bytes + 1};
    h.tiles = in.u16_be(at + 18);
    h.rle = compression == 1;
    h.depth = (flags & kFlagZ) != 0;
    if (width > INT32_MAX || height > INT32_MAX)
        return in.fail(at, cat("image of ", width, " x ", height, " pixels is too large"));
    h.width = static_cast<int>(width);
    h.height = static_cast<int>(height);
    return h;
}

DataTypeId type_of(const Layout& l) {
    if (l.bytes == 2) return l.channels == 4 ? DataTypeId::kRgba16 : DataTypeId::kRgb16;
    return l.channels == 4 ? DataTypeId::kRgba : DataTypeId::kRgb;
}

bool is_id(const ByteReader& in, std::size_t at, const char* id) {
    return std::memcmp(in.span(at, 4).data(), id, 4) == 0;
}

/// The ZBUF value of a depth: 1/depth (−1/z of the eye-space z), 0 for no hit (depth 0) and
/// for anything that is not a positive finite depth.
float stored_depth(float depth) {
    return depth > 0.0f && std::isfinite(depth) ? 1.0f / depth : 0.0f;
}

/// The depth of a ZBUF value: its reciprocal; 0 (and anything not positive) is no hit.
float read_depth(float stored) {
    return stored > 0.0f && std::isfinite(stored) ? 1.0f / stored : 0.0f;
}

/// The whole file: the colour and, if `depth`, its ZBUF chunks (checked by the caller).
bool write_iff(const fb::TypedImage& image, const fb::TypedImage* depth, ByteSink& sink) {
    if (!check_write_size(image, "iff", kIffMaxDimension, kIffMaxDimension,
                          "Maya IFF tiles address 1 to 65535 pixels in each direction", sink))
        return false;
    const int columns = (image.width + kTile - 1) / kTile;
    const int rows = (image.height + kTile - 1) / kTile;
    const std::size_t tiles = static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows);
    if (tiles > 0xffff) {
        sink.fail(cat("cannot write a ", image.width, " x ", image.height,
                      " image as \"iff\": it needs ", tiles,
                      " tiles of 64 x 64, the header "
                      "counts at most 65535"));
        return false;
    }
    // The depths as ZBUF stores them, each float's bits in a z image.
    fb::TypedImage zbuf;
    if (depth) {
        zbuf.allocate(DataTypeId::kZ, image.width, image.height);
        for (int y = 0; y < image.height; ++y)
            for (int x = 0; x < image.width; ++x)
                zbuf.set_uint(x, y, 0,
                              std::bit_cast<std::uint32_t>(stored_depth(depth->float_at(x, y, 0))));
    }
    const Layout l{image.components(), fb::component_bytes(image.component())};
    // Every RGBA chunk, then every ZBUF chunk: OpenImageIO 2.4 misreads the colour when a
    // ZBUF chunk comes between RGBA chunks (skipping it, it seeks to the chunk's size as an
    // absolute offset); after the last RGBA chunk it never looks. The tiles are coded in
    // parallel, each into its own buffer; the chunks then go to the sink in order, without a
    // copy of the whole TBMP form (its size is known once every tile is coded).
    std::vector<std::vector<std::uint8_t>> coded[2];
    std::size_t tbmp_size = 4;  // "TBMP"
    for (const bool zpass : {false, true}) {
        if (zpass && !depth) break;
        coded[zpass] = encode_items(tiles, [&](std::size_t i, std::vector<std::uint8_t>& out) {
            thread_local std::vector<std::uint8_t> planes;
            const int tx = static_cast<int>(i % static_cast<std::size_t>(columns));
            const int ty = static_cast<int>(i / static_cast<std::size_t>(columns));
            const Tile r{tx * kTile, ty * kTile, std::min(image.width, (tx + 1) * kTile) - 1,
                         std::min(image.height, (ty + 1) * kTile) - 1};
            encode_tile(zpass ? zbuf : image, zpass ? kDepthLayout : l, r, planes, out);
            return true;
        });
        for (const std::vector<std::uint8_t>& tile : coded[zpass])
            tbmp_size += 8 + padded4(tile.size());
    }
    if (tbmp_size > UINT32_MAX - 64) {
        sink.fail(
            "cannot write the image as \"iff\": its tiles pass the 4 GiB an IFF chunk size "
            "holds");
        return false;
    }
    sink.put_bytes("FOR4", 4);
    sink.put_u32_be(static_cast<std::uint32_t>(4 + 8 + kTbhdSize + 8 + tbmp_size));
    sink.put_bytes("CIMGTBHD", 8);
    sink.put_u32_be(kTbhdSize);
    sink.put_u32_be(static_cast<std::uint32_t>(image.width));
    sink.put_u32_be(static_cast<std::uint32_t>(image.height));
    sink.put_u16_be(1);
    sink.put_u16_be(1);
    sink.put_u32_be((l.channels == 4 ? kFlagRgb | kFlagAlpha : kFlagRgb) | (depth ? kFlagZ : 0));
    sink.put_u16_be(static_cast<std::uint16_t>(l.bytes - 1));
    sink.put_u16_be(static_cast<std::uint16_t>(tiles));
    sink.put_u32_be(1);
    sink.put_bytes("FOR4", 4);
    sink.put_u32_be(static_cast<std::uint32_t>(tbmp_size));
    sink.put_bytes("TBMP", 4);
    for (const bool zpass : {false, true})
        for (const std::vector<std::uint8_t>& tile : coded[zpass]) {
            sink.put_bytes(zpass ? "ZBUF" : "RGBA", 4);
            sink.put_u32_be(static_cast<std::uint32_t>(tile.size()));
            sink.put_bytes(tile);
            for (std::size_t pad = tile.size(); pad < padded4(tile.size()); ++pad)
                sink.put_u8(0);
        }
    return sink.ok();
}

bool write_maya_iff(const fb::TypedImage& image, const WriteOptions&, ByteSink& sink) {
    return write_iff(image, nullptr, sink);
}

bool write_maya_iff_layers(std::span<const Layer> layers, const WriteOptions&, ByteSink& sink) {
    const fb::TypedImage* colour = nullptr;
    const fb::TypedImage* depth = nullptr;
    for (const Layer& l : layers) {
        const fb::TypedImage*& slot = l.image && l.image->type == DataTypeId::kZ ? depth : colour;
        if (!l.image || slot) {
            sink.fail("internal error: an \"iff\" file holds one colour item and one z at most");
            return false;
        }
        slot = l.image;
    }
    if (!colour || (depth && (depth->width != colour->width || depth->height != colour->height))) {
        sink.fail("internal error: an \"iff\" file needs its colour, and a depth of its size");
        return false;
    }
    return write_iff(*colour, depth, sink);
}

}  // namespace

std::vector<std::string> maya_iff_channel_names(fb::BufferId, DataTypeId type, fb::UserContent,
                                                int) {
    if (fb::data_type(type).semantic == fb::Semantic::kDepth) return {"Z"};
    if (fb::data_type(type).components == 4) return {"R", "G", "B", "A"};
    return {"R", "G", "B"};
}

namespace {

/// Where a file's header and tiles are, found by walking its chunks; the pixels come after.
struct ChunkIndex {
    std::optional<Header> header;
    std::vector<TileChunk> tiles, ztiles;
    std::size_t area = 0, zarea = 0;  // pixels the colour and the depth tiles cover
};

/// Checks and indexes the RGBA (`rgba`) or ZBUF chunk at `at` of `size` bytes.
bool index_tile(const ByteReader& in, std::size_t at, std::size_t size, bool rgba,
                ChunkIndex& index) {
    const std::size_t data = at + 8;
    const Header& header = *index.header;
    const char* what = rgba ? "tile" : "depth tile";
    if (size < 8) return in.fail(at + 4, cat(what, " chunk of ", size, " bytes"));
    const Tile t{in.u16_be(data), in.u16_be(data + 2), in.u16_be(data + 4), in.u16_be(data + 6)};
    const std::size_t number = rgba ? index.tiles.size() : index.ztiles.size();
    if (t.x1 > t.x2 || t.y1 > t.y2 || t.x2 >= header.width || t.y2 >= header.height)
        return in.fail(data,
                       cat(what, " ", number, " (", t.x1, ", ", t.y1, ") to (", t.x2, ", ", t.y2,
                           ") lies outside the ", header.width, " x ", header.height, " image"));
    const Layout& l = rgba ? header.layout : kDepthLayout;
    const std::size_t values = t.pixels() * static_cast<std::size_t>(l.planes());
    const bool compressed = header.rle && size - 8 < values;
    // Two bytes of run-length code at most 128 values.
    if (compressed && values > 64 * (size - 8))
        return in.fail(data, cat(what, " ", number, " claims ", values, " values, its ", size - 8,
                                 " bytes of run-length data code at most ", 64 * (size - 8)));
    (rgba ? index.tiles : index.ztiles).push_back({t, data + 8, data + size, compressed});
    (rgba ? index.area : index.zarea) += t.pixels();
    return true;
}

/// Walks the chunks of the CIMG form of `form_size` bytes and of the TBMP form inside it.
std::optional<ChunkIndex> index_chunks(const ByteReader& in, std::size_t form_size) {
    ChunkIndex index;
    // Chunks of the form, and of the TBMP form inside it: [at, end) and the TBMP's end.
    std::size_t at = 12, end = 8 + form_size, tbmp_end = 0;
    while (at < end) {
        if (tbmp_end != 0 && at >= tbmp_end) tbmp_end = 0;
        if (end - at < 8) return in.fail(at, cat(end - at, " stray bytes at the end of a form"));
        const std::size_t size = in.u32_be(at + 4);
        const std::size_t data = at + 8;
        const std::size_t limit = tbmp_end != 0 ? tbmp_end : end;
        if (size > limit - data)
            return in.fail(at + 4,
                           cat("chunk of ", size, " bytes passes the end of its form at ", limit));
        const std::size_t next = data + ((size + 3) & ~std::size_t{3});
        const bool rgba = is_id(in, at, "RGBA"), zbuf = is_id(in, at, "ZBUF");
        if (is_id(in, at, "TBHD")) {
            index.header = read_tbhd(in, data, size);
            const Header* h = index.header ? &*index.header : nullptr;
            if (!h || !check_read_size(in, data, h->width, h->height, type_of(h->layout)))
                return std::nullopt;
        } else if (is_id(in, at, "FOR4") && size >= 4 && is_id(in, data, "TBMP")) {
            if (!index.header) return in.fail(at, "tiles (FOR4 TBMP) before the TBHD header");
            tbmp_end = data + size;
            at = data + 4;
            continue;
        } else if (tbmp_end != 0 && (rgba || (zbuf && index.header->depth))) {
            if (!index_tile(in, at, size, rgba, index)) return std::nullopt;
        }
        // Padding may be missing after the last chunk.
        at = std::min(next, tbmp_end != 0 ? tbmp_end : end);
    }
    return index;
}

/// The header's tile count and image size against the tiles found.
bool check_coverage(const ByteReader& in, const ChunkIndex& index) {
    if (!index.header) return in.fail(12, "no TBHD header in the CIMG form");
    const Header& header = *index.header;
    if (index.tiles.size() != header.tiles)
        return in.fail(in.size(), cat("the header announces ", header.tiles,
                                      " tiles, the file holds ", index.tiles.size()));
    if (header.depth && index.ztiles.size() != header.tiles)
        return in.fail(in.size(), cat("the header announces ", header.tiles,
                                      " tiles with depth (flag 4), the file holds ",
                                      index.ztiles.size(), " ZBUF chunks"));
    const std::size_t pixels =
        static_cast<std::size_t>(header.width) * static_cast<std::size_t>(header.height);
    const bool short_colour = index.area < pixels;
    if (short_colour || (header.depth && index.zarea < pixels))
        return in.fail(in.size(), cat("the ", short_colour ? "tiles" : "depth tiles",
                                      " cover at most ", short_colour ? index.area : index.zarea,
                                      " of the image's ", pixels, " pixels"));
    return true;
}

/// Decodes `chunks` of `layout` into `image` (allocated); `what` names them in errors.
bool decode_tiles(const ByteReader& in, const std::vector<TileChunk>& chunks, const Layout& layout,
                  const char* what, fb::TypedImage& image) {
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        const TileChunk& c = chunks[i];
        if (!decode_tile(in, c.data, c.end, layout, c.compressed, c.tile, what, static_cast<int>(i),
                         image))
            return false;
    }
    return true;
}

/// The colour layer and, where the header has flag 4, the depth, from checked chunks.
std::optional<std::vector<ImageLayer>> decode_layers(const ByteReader& in,
                                                     const ChunkIndex& index) {
    const Header& header = *index.header;
    std::vector<ImageLayer> layers(1);
    ImageLayer& colour = layers.front();
    colour.image.allocate(type_of(header.layout), header.width, header.height);
    colour.label = header.layout.channels == 4 ? "RGBA" : "RGB";
    colour.channels = maya_iff_channel_names(fb::BufferId::kRgba, colour.image.type, {}, 0);
    if (!decode_tiles(in, index.tiles, header.layout, "tile", colour.image)) return std::nullopt;
    if (!header.depth) return layers;
    ImageLayer depth;
    depth.label = "Z";
    depth.channels = {"Z"};
    depth.image.allocate(DataTypeId::kZ, header.width, header.height);
    if (!decode_tiles(in, index.ztiles, kDepthLayout, "depth tile", depth.image))
        return std::nullopt;
    for (int y = 0; y < header.height; ++y)
        for (int x = 0; x < header.width; ++x)
            depth.image.set_float(x, y, 0,
                                  read_depth(std::bit_cast<float>(depth.image.uint_at(x, y, 0))));
    layers.push_back(std::move(depth));
    return layers;
}

}  // namespace

std::optional<std::vector<ImageLayer>> read_maya_iff_layers(std::span<const std::uint8_t> bytes,
                                                            const std::string& path,
                                                            std::string& error) {
    const ByteReader in(bytes, path, error);
    if (!in.has(0, 12)) return in.truncated(0, 12, "the FOR4 CIMG form");
    if (!is_id(in, 0, "FOR4") || !is_id(in, 8, "CIMG"))
        return in.fail(0, "not a Maya IFF image: it does not start with FOR4 … CIMG");
    const std::size_t form_size = in.u32_be(4);
    if (!in.has(8, form_size)) return in.truncated(8, form_size, "the CIMG form");
    // First the chunks: the header and where each tile's data is, checked; pixels come after.
    const std::optional<ChunkIndex> index = index_chunks(in, form_size);
    if (!index || !check_coverage(in, *index)) return std::nullopt;
    return decode_layers(in, *index);
}

std::optional<fb::TypedImage> read_maya_iff(std::span<const std::uint8_t> bytes,
                                            const std::string& path, std::string& error) {
    std::optional<std::vector<ImageLayer>> layers = read_maya_iff_layers(bytes, path, error);
    if (!layers) return std::nullopt;
    return std::move(layers->front().image);
}

bool sniff_maya_iff(std::span<const std::uint8_t> head) {
    return head.size() >= 12 && std::memcmp(head.data(), "FOR4", 4) == 0 &&
           std::memcmp(head.data() + 8, "CIMG", 4) == 0;
}

// Several types: the colour and, beside it, its depth as a ZBUF chunk ("+rgba,z").
const FormatDesc& maya_iff_format() {
    static const FormatDesc kRow = {
        .keyword = "iff",
        .extensions = {"iff"},
        .types = {DataTypeId::kRgb, DataTypeId::kRgba, DataTypeId::kRgb16, DataTypeId::kRgba16,
                  DataTypeId::kRgbe},
        .compression = "RLE",
        .line_order = LineOrder::kBottomUp,
        .description = "Alias|Wavefront Maya 8-bit or 16-bit RGB or RGBA image, depth beside",
        .max_dimension = kIffMaxDimension,
        .encode = write_maya_iff,
        .read = read_maya_iff,
        .sniff = sniff_maya_iff,
        .multi_type = true,
        .encode_layers = write_maya_iff_layers,
        .channel_names = maya_iff_channel_names,
        .read_layers = read_maya_iff_layers,
        .beside_types = {DataTypeId::kZ},
    };
    return kRow;
}

}  // namespace fbtrace::output
