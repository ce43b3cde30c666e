// mental images' memory-mappable image format (`map`). The seed names it ("mental images
// memory map", any type); its layout is undocumented, so this one is ours (SPEC.md §5): a
// program can map the file and use each level's rows in place, in the writer's byte order.
//
// Format reference: SPEC.md §5 "map" (magic 'MItx', host byte order, directory, planar
// scanlines, optional pyramid of 2 × 2 box levels). Every field in the writer's byte order;
// a reader on the other byte order recognises the swapped magic and swaps every field and
// every 2- and 4-byte component.
//
//   offset      size  field
//   0           4     magic: u32 0x4D497478 ('M' 'I' 't' 'x' read big-endian), so a
//                     little-endian file starts "xtIM" and a big-endian one "MItx"
//   4           4     version: 1
//   8           4     width of level 0
//   12          4     height of level 0
//   16          4     components per pixel (1 to 4)
//   20          4     bytes per component: 1, 2 or 4 (bit: 1 byte a pixel holding 0 or 1)
//   24          16    data type keyword, ASCII, NUL-padded ("rgba_16", "tag", ...)
//   40          4     levels L: 1 without a pyramid; else down to 1 × 1
//   44          4     0 (reserved)
//   48          24·L  directory, one entry per level: width u32, height u32, offset u64 (from
//                     the start of the file, a multiple of 64), size u64 (bytes)
//   offset_k    size  level k: rows bottom to top; within a row every pixel's component 0,
//                     then every pixel's component 1, ... (planar scanlines); no row padding
//
// Level k+1 is ceil(w/2) × ceil(h/2) of level k, each pixel the 2 × 2 box of its four sources
// (the last row and column repeated at odd edges): the mean for 8-, 16-bit (rounded), half
// and float components, RGBE decoded, averaged and re-encoded; the maximum for labels (tag,
// u32) and bits, as labels are never averaged.
#include "output/formats/map_image.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <vector>

#include "framebuffers/base/checked.h"
#include "framebuffers/convert.h"
#include "framebuffers/half.h"
#include "output/formats/format_io.h"

namespace fbtrace::output {
namespace {

using fb::ComponentType;

constexpr std::uint32_t kMagic = 0x4D497478u;  // 'MItx'
constexpr std::uint32_t kVersion = 1;
constexpr std::size_t kHeaderSize = 48;
constexpr std::size_t kEntrySize = 24;
constexpr std::size_t kTypeField = 16;
constexpr std::size_t kAlign = 64;

std::size_t aligned(std::size_t n) {
    return (n + kAlign - 1) / kAlign * kAlign;
}

/// One pyramid level down: ceil(w/2) × ceil(h/2), 2 × 2 boxes, edges repeated.
fb::TypedImage half_size(const fb::TypedImage& in) {
    fb::TypedImage out;
    out.allocate(in.type, (in.width + 1) / 2, (in.height + 1) / 2);
    const int n = in.components();
    const ComponentType c = in.component();
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            const int x0 = 2 * x, x1 = std::min(2 * x + 1, in.width - 1);
            const int y0 = 2 * y, y1 = std::min(2 * y + 1, in.height - 1);
            const std::array<std::pair<int, int>, 4> src = {
                {{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}}};
            if (in.type == fb::DataTypeId::kRgbe) {
                float sum[3] = {0, 0, 0};
                for (auto [sx, sy] : src) {
                    std::uint8_t e[4];
                    float rgb[3];
                    for (int k = 0; k < 4; ++k)
                        e[k] = static_cast<std::uint8_t>(in.uint_at(sx, sy, k));
                    fb::rgbe_decode(e, rgb);
                    for (int k = 0; k < 3; ++k)
                        sum[k] += rgb[k] / 4;
                }
                std::uint8_t e[4];
                fb::rgbe_encode(sum, e);
                for (int k = 0; k < 4; ++k)
                    out.set_uint(x, y, k, e[k]);
                continue;
            }
            for (int k = 0; k < n; ++k) {
                if (c == ComponentType::kU32 || c == ComponentType::kBit) {
                    std::uint32_t m = 0;
                    for (auto [sx, sy] : src)
                        m = std::max(m, in.uint_at(sx, sy, k));
                    out.set_uint(x, y, k, m);
                } else if (c == ComponentType::kU8 || c == ComponentType::kU16) {
                    std::uint32_t s = 2;
                    for (auto [sx, sy] : src)
                        s += in.uint_at(sx, sy, k);
                    out.set_uint(x, y, k, s / 4);
                } else {
                    float s = 0;
                    for (auto [sx, sy] : src)
                        s += in.float_at(sx, sy, k) / 4;
                    out.set_float(x, y, k, s);
                }
            }
        }
    return out;
}

/// Component `c` of `w` interleaved pixels of `n` components of `Size` bytes, as one plane.
template <std::size_t Size>
void deinterleave(const std::uint8_t* in, std::uint8_t* plane, std::size_t w, int n, int c) {
    const std::size_t step = static_cast<std::size_t>(n) * Size;
    in += static_cast<std::size_t>(c) * Size;
    for (std::size_t x = 0; x < w; ++x)
        std::memcpy(plane + x * Size, in + x * step, Size);
}

/// Level bytes in file order: rows bottom-up, planar within a row, host byte order.
void put_level(const fb::TypedImage& im, ByteSink& sink) {
    const int n = im.components();
    const std::size_t size = static_cast<std::size_t>(fb::component_bytes(im.component()));
    const std::size_t w = static_cast<std::size_t>(im.width);
    std::vector<std::uint8_t> row(w * n * size);
    for (int y = 0; y < im.height && sink.ok(); ++y) {
        const std::uint8_t* in = im.bytes.data() + static_cast<std::size_t>(y) * w * n * size;
        for (int c = 0; c < n; ++c) {
            std::uint8_t* plane = row.data() + static_cast<std::size_t>(c) * w * size;
            switch (size) {
                case 1:
                    deinterleave<1>(in, plane, w, n, c);
                    break;
                case 2:
                    deinterleave<2>(in, plane, w, n, c);
                    break;
                default:
                    deinterleave<4>(in, plane, w, n, c);
                    break;
            }
        }
        sink.put_bytes(row);
    }
}

/// A checked view of a map file's header and directory.
struct MapHeader {
    bool swapped = false;
    fb::DataTypeId type = fb::DataTypeId::kRgba;
    struct Level {
        int width;
        int height;
        std::size_t offset;
        std::size_t size;
    };
    std::vector<Level> levels;
};

std::uint32_t load32(std::span<const std::uint8_t> b, std::size_t at, bool swapped) {
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return swapped ? __builtin_bswap32(v) : v;
}

std::uint64_t load64(std::span<const std::uint8_t> b, std::size_t at, bool swapped) {
    std::uint64_t v;
    std::memcpy(&v, b.data() + at, 8);
    return swapped ? __builtin_bswap64(v) : v;
}

std::optional<MapHeader> parse(std::span<const std::uint8_t> b, const std::string& path,
                               std::string& error) {
    const ByteReader in(b, path, error);
    if (b.size() < kHeaderSize) {
        std::string e = "file truncated: " + std::to_string(b.size());
        e += " bytes, a map header has 48";
        return in.fail(b.size(), e);
    }
    MapHeader h;
    const std::uint32_t magic = load32(b, 0, false);
    if (magic != kMagic && magic != __builtin_bswap32(kMagic)) return in.fail(0, "not a map file");
    h.swapped = magic != kMagic;
    const std::uint32_t version = load32(b, 4, h.swapped);
    if (version != kVersion) return in.fail(4, "unknown map version " + std::to_string(version));
    char name[kTypeField + 1] = {};
    std::memcpy(name, b.data() + 24, kTypeField);
    const std::optional<fb::DataTypeId> type = fb::find_data_type(name);
    if (!type) return in.fail(24, "unknown data type \"" + std::string(name) + "\"");
    h.type = fb::canonical_type(*type);  // "s_16" (older files) is a_16
    const fb::DataTypeDesc& d = fb::data_type(h.type);
    if (load32(b, 16, h.swapped) != static_cast<std::uint32_t>(d.components))
        return in.fail(16, "component count does not match type \"" + std::string(name) + "\"");
    if (load32(b, 20, h.swapped) != static_cast<std::uint32_t>(fb::component_bytes(d.component)))
        return in.fail(20, "component size does not match type \"" + std::string(name) + "\"");
    const std::uint32_t levels = load32(b, 40, h.swapped);
    if (levels < 1 || levels > 64) return in.fail(40, "bad level count " + std::to_string(levels));
    if (b.size() < kHeaderSize + kEntrySize * levels)
        return in.fail(b.size(), "directory truncated");
    const std::size_t pixel_bytes =
        static_cast<std::size_t>(d.components) * fb::component_bytes(d.component);
    for (std::uint32_t k = 0; k < levels; ++k) {
        const std::size_t at = kHeaderSize + kEntrySize * k;
        const std::uint32_t w = load32(b, at, h.swapped);
        const std::uint32_t ht = load32(b, at + 4, h.swapped);
        const std::uint64_t offset = load64(b, at + 8, h.swapped);
        const std::uint64_t size = load64(b, at + 16, h.swapped);
        if (w == 0 || ht == 0 || w > 0x7fffffffu || ht > 0x7fffffffu)
            return in.fail(at, "bad level size");
        const std::optional<std::size_t> need =
            checked_image_size(static_cast<int>(w), static_cast<int>(ht), pixel_bytes);
        if (!need || size != *need) return in.fail(at + 16, "level size does not match its pixels");
        if (offset > b.size() || size > b.size() - offset) {
            std::string e = "file truncated: level " + std::to_string(k);
            e += " ends at " + std::to_string(offset + size);
            e += ", the file has " + std::to_string(b.size()) + " bytes";
            return in.fail(at + 8, e);
        }
        h.levels.push_back({static_cast<int>(w), static_cast<int>(ht),
                            static_cast<std::size_t>(offset), static_cast<std::size_t>(size)});
    }
    if (static_cast<std::uint32_t>(h.levels[0].width) != load32(b, 8, h.swapped) ||
        static_cast<std::uint32_t>(h.levels[0].height) != load32(b, 12, h.swapped))
        return in.fail(8, "image size does not match level 0");
    return h;
}

/// Read-only mapping of a whole file, unmapped when destroyed.
class MappedFile {
  public:
    MappedFile() = default;
    ~MappedFile() {
        if (data_) munmap(data_, size_);
    }
    MappedFile(const MappedFile&) = delete;
    MappedFile& operator=(const MappedFile&) = delete;

    bool open(const std::filesystem::path& path, std::string& error) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) {
            error = path.string() + ": cannot open: " + std::strerror(errno);
            return false;
        }
        struct stat st {};
        if (fstat(fd, &st) != 0 || st.st_size <= 0) {
            error = path.string() + ": cannot map: " +
                    (st.st_size <= 0 ? std::string("empty file") : std::strerror(errno));
            ::close(fd);
            return false;
        }
        size_ = static_cast<std::size_t>(st.st_size);
        void* p = mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
        ::close(fd);
        if (p == MAP_FAILED) {
            error = path.string() + ": cannot map: " + std::strerror(errno);
            return false;
        }
        data_ = p;
        return true;
    }
    std::span<const std::uint8_t> bytes() const {
        return {static_cast<const std::uint8_t*>(data_), size_};
    }

  private:
    void* data_ = nullptr;
    std::size_t size_ = 0;
};

bool write_map(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink) {
    if (image.width < 1 || image.height < 1) {
        sink.fail("cannot write an empty image as \"map\"");
        return false;
    }
    std::vector<fb::TypedImage> pyramid;
    if (options.pyramid) {
        const fb::TypedImage* level = &image;
        while (level->width > 1 || level->height > 1) {
            pyramid.push_back(half_size(*level));
            level = &pyramid.back();
        }
    }
    const auto levels = static_cast<std::uint32_t>(1 + pyramid.size());
    const auto level_image = [&](std::size_t k) -> const fb::TypedImage& {
        return k == 0 ? image : pyramid[k - 1];
    };
    const fb::DataTypeDesc& d = fb::data_type(image.type);
    const auto put32 = [&](std::uint32_t v) { sink.put_bytes(&v, 4); };
    const auto put64 = [&](std::uint64_t v) { sink.put_bytes(&v, 8); };
    put32(kMagic);
    put32(kVersion);
    put32(static_cast<std::uint32_t>(image.width));
    put32(static_cast<std::uint32_t>(image.height));
    put32(static_cast<std::uint32_t>(d.components));
    put32(static_cast<std::uint32_t>(fb::component_bytes(d.component)));
    // A synonym (s_16) is stored as the type it stands for (a_16): the same file.
    const std::string_view keyword = fb::data_type(fb::canonical_type(image.type)).name;
    std::array<char, kTypeField> name{};
    std::memcpy(name.data(), keyword.data(), std::min(keyword.size(), kTypeField));
    sink.put_bytes(name.data(), name.size());
    put32(levels);
    put32(0);
    std::size_t offset = aligned(kHeaderSize + kEntrySize * levels);
    for (std::size_t k = 0; k < levels; ++k) {
        const fb::TypedImage& im = level_image(k);
        put32(static_cast<std::uint32_t>(im.width));
        put32(static_cast<std::uint32_t>(im.height));
        put64(offset);
        put64(im.bytes.size());
        offset = aligned(offset + im.bytes.size());
    }
    for (std::size_t k = 0; k < levels && sink.ok(); ++k) {
        sink.put_zeros(aligned(sink.size()) - sink.size());
        put_level(level_image(k), sink);
    }
    return sink.ok();
}

}  // namespace

std::optional<int> map_levels(std::span<const std::uint8_t> bytes, const std::string& path,
                              std::string& error) {
    const std::optional<MapHeader> h = parse(bytes, path, error);
    if (!h) return std::nullopt;
    return static_cast<int>(h->levels.size());
}

std::optional<fb::TypedImage> read_map_level(std::span<const std::uint8_t> bytes, int level,
                                             const std::string& path, std::string& error) {
    const std::optional<MapHeader> h = parse(bytes, path, error);
    if (!h) return std::nullopt;
    if (level < 0 || static_cast<std::size_t>(level) >= h->levels.size())
        return ByteReader(bytes, path, error)
            .fail(40, cat("no level ", level, " (the file has ", h->levels.size(), ")"));
    const MapHeader::Level& l = h->levels[static_cast<std::size_t>(level)];
    fb::TypedImage im;
    im.allocate(h->type, l.width, l.height);
    const int n = im.components();
    const std::size_t size = static_cast<std::size_t>(fb::component_bytes(im.component()));
    const std::size_t w = static_cast<std::size_t>(l.width);
    const std::uint8_t* data = bytes.data() + l.offset;
    for (int y = 0; y < l.height; ++y) {
        const std::uint8_t* row = data + static_cast<std::size_t>(y) * w * n * size;
        std::uint8_t* out = im.bytes.data() + static_cast<std::size_t>(y) * w * n * size;
        for (int c = 0; c < n; ++c)
            for (std::size_t x = 0; x < w; ++x) {
                std::uint8_t* to = out + (x * n + c) * size;
                std::memcpy(to, row + (c * w + x) * size, size);
                if (h->swapped) std::reverse(to, to + size);
            }
    }
    if (im.component() == ComponentType::kBit)
        for (std::uint8_t& v : im.bytes)
            v = v != 0;
    return im;
}

std::optional<fb::TypedImage> read_map(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error) {
    return read_map_level(bytes, 0, path, error);
}

std::optional<fb::TypedImage> read_map_file(const std::filesystem::path& path, int level,
                                            std::string& error) {
    MappedFile file;
    if (!file.open(path, error)) return std::nullopt;
    return read_map_level(file.bytes(), level, path.string(), error);
}

bool sniff_map(std::span<const std::uint8_t> head) {
    if (head.size() < 4) return false;
    std::uint32_t v;
    std::memcpy(&v, head.data(), 4);
    return v == kMagic || v == __builtin_bswap32(kMagic);
}

const FormatDesc& map_format() {
    static const FormatDesc kRow = {
        .keyword = "map",
        .extensions = {"map"},
        .types = every_type(),
        .compression = "--",
        .line_order = LineOrder::kBottomUp,
        .description = "mental images memory map (host byte order, optional pyramid)",
        .max_dimension = kMapMaxDimension,
        .encode = write_map,
        .read = read_map,
        .sniff = sniff_map,
    };
    return kRow;
}

}  // namespace fbtrace::output
