// The samples file (docs/samples-file.md): little-endian chunks — a frame header with the
// plan, one chunk per tile with its pixels' sample counts and records, an end-of-frame check.
#include "framebuffers/sample_file.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

namespace fbtrace::fb {
namespace {

constexpr char kFrameTag[4] = {'F', 'R', 'A', 'M'};
constexpr char kTileTag[4] = {'T', 'I', 'L', 'E'};
constexpr char kEndTag[4] = {'E', 'N', 'D', 'F'};
/// Per sample before its columns: x, y, time.
constexpr std::size_t kSampleHead = 3;

// Little-endian writes.
struct Writer {
    std::vector<std::uint8_t>& out;
    void u8(std::uint32_t v) { out.push_back(static_cast<std::uint8_t>(v)); }
    void u32(std::uint32_t v) {
        for (int k = 0; k < 4; ++k)
            out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
    }
    void u64(std::uint64_t v) {
        u32(static_cast<std::uint32_t>(v));
        u32(static_cast<std::uint32_t>(v >> 32));
    }
    void i32(int v) { u32(static_cast<std::uint32_t>(v)); }
    void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
    void text(const std::string& s) {
        u32(static_cast<std::uint32_t>(s.size()));
        out.insert(out.end(), s.begin(), s.end());
    }
    void tag(const char (&t)[4]) {
        for (const char c : t)
            out.push_back(static_cast<std::uint8_t>(c));
    }
    void rect(const PixelRect& r) { i32(r.x0), i32(r.y0), i32(r.x1), i32(r.y1); }
    // A chunk: its tag and a length patched by end_chunk().
    std::size_t begin_chunk(const char (&t)[4]) {
        tag(t);
        u32(0);
        return out.size();
    }
    void end_chunk(std::size_t start) {
        const auto n = static_cast<std::uint32_t>(out.size() - start);
        for (int k = 0; k < 4; ++k)
            out[start - 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(n >> (8 * k));
    }
};

// Little-endian reads with bounds checks; the first failure is kept with its offset.
struct Reader {
    std::span<const std::uint8_t> bytes;
    std::size_t pos = 0;
    std::string failure;
    std::size_t failed_at = 0;

    bool ok() const { return failure.empty(); }
    bool fail(const std::string& what) {
        if (ok()) failure = what, failed_at = pos;
        return false;
    }
    bool need(std::size_t n) {
        if (!ok()) return false;
        if (bytes.size() - pos < n) return fail("the file ends inside a record");
        return true;
    }
    std::uint32_t u32() {
        if (!need(4)) return 0;
        std::uint32_t v = 0;
        for (int k = 0; k < 4; ++k)
            v |= static_cast<std::uint32_t>(bytes[pos + static_cast<std::size_t>(k)]) << (8 * k);
        pos += 4;
        return v;
    }
    std::uint8_t u8() {
        if (!need(1)) return 0;
        return bytes[pos++];
    }
    std::uint64_t u64() {
        const std::uint64_t lo = u32();
        return lo | static_cast<std::uint64_t>(u32()) << 32;
    }
    int i32() { return static_cast<int>(u32()); }
    float f32() { return std::bit_cast<float>(u32()); }
    std::string text() {
        const std::uint32_t n = u32();
        if (!need(n)) return {};
        std::string s(reinterpret_cast<const char*>(bytes.data() + pos), n);
        pos += n;
        return s;
    }
    PixelRect rect() {
        PixelRect r;
        r.x0 = i32(), r.y0 = i32(), r.x1 = i32(), r.y1 = i32();
        return r;
    }
};

void write_plan(Writer& w, const Plan& plan) {
    w.u8(plan.lighting ? 1 : 0);
    w.u8(static_cast<std::uint32_t>(plan.filter.kind));
    w.f32(plan.filter.width);
    w.f32(plan.filter.height);
    w.u32(kBufferCount);
    for (const BufferPlan& b : plan.buffers) {
        w.u8((b.modes[0] ? 1u : 0u) | (b.modes[1] ? 2u : 0u));
        w.u8(static_cast<std::uint32_t>(b.precision));
        w.u8(b.integer ? 1 : 0);
        w.u8(0);
        w.u32(static_cast<std::uint32_t>(b.components));
    }
    for (const UserBufferDecl& u : plan.user) {
        w.u8(u.declared ? 1 : 0);
        w.u8(static_cast<std::uint32_t>(u.type));
        w.u8(static_cast<std::uint32_t>(u.mode));
        w.u8(static_cast<std::uint32_t>(u.content));
    }
    for (std::size_t layer = 0; layer < plan.crypto.size(); ++layer) {
        w.u32(static_cast<std::uint32_t>(plan.crypto_ranks[layer]));
        w.u8(plan.crypto_data[layer] ? 1 : 0);
        w.u32(static_cast<std::uint32_t>(plan.crypto[layer].names.size()));
        for (const std::string& name : plan.crypto[layer].names)
            w.text(name);
    }
}

bool read_plan(Reader& r, Plan& plan) {
    plan.lighting = r.u8() != 0;
    const std::uint8_t filter = r.u8();
    plan.filter.width = r.f32();
    plan.filter.height = r.f32();
    if (filter > static_cast<std::uint8_t>(FilterKind::kLanczos)) return r.fail("unknown filter");
    plan.filter.kind = static_cast<FilterKind>(filter);
    // The widths a scene or --filter may give (renderer/limits.h: 256 pixels).
    if (!(plan.filter.width > 0 && plan.filter.height > 0 && plan.filter.width <= 256 &&
          plan.filter.height <= 256))
        return r.fail("a filter width outside 0..256 pixels");
    if (r.u32() != kBufferCount) return r.fail("a different number of buffer kinds");
    for (BufferPlan& b : plan.buffers) {
        const std::uint8_t modes = r.u8();
        const std::uint8_t precision = r.u8();
        b.integer = r.u8() != 0;
        r.u8();
        b.components = static_cast<int>(r.u32());
        if (modes > 3 || precision > static_cast<std::uint8_t>(Precision::kFloat) ||
            b.components < 0 || b.components > kMaxRanks * (2 + kRankData) + kDeepComponents)
            return r.fail("a bad buffer plan");
        b.modes = {(modes & 1) != 0, (modes & 2) != 0};
        b.precision = static_cast<Precision>(precision);
    }
    for (UserBufferDecl& u : plan.user) {
        u.declared = r.u8() != 0;
        const std::uint8_t type = r.u8(), mode = r.u8(), content = r.u8();
        if (type >= kDataTypeCount || mode > 1 || content >= kUserContentCount)
            return r.fail("a bad user buffer declaration");
        u.type = static_cast<DataTypeId>(type);
        u.mode = static_cast<Interp>(mode);
        u.content = static_cast<UserContent>(content);
    }
    for (std::size_t layer = 0; layer < plan.crypto.size(); ++layer) {
        plan.crypto_ranks[layer] = static_cast<int>(r.u32());
        plan.crypto_data[layer] = r.u8() != 0;
        const std::uint32_t names = r.u32();
        if (plan.crypto_ranks[layer] < 0 || plan.crypto_ranks[layer] > kMaxRanks ||
            names > r.bytes.size())
            return r.fail("a bad Cryptomatte layer");
        for (std::uint32_t k = 0; k < names && r.ok(); ++k)
            plan.crypto[layer].add(r.text());
    }
    if (!r.ok()) return false;
    // Every buffer's shape must be the one its kind and the user buffers give: the resolve
    // relies on planes and sample columns agreeing.
    for (const BufferKind& kind : kBufferKinds) {
        const BufferPlan& b = plan[kind.id];
        if (!b.planned()) {
            if (b.components != 0 || b.integer) return r.fail("a bad buffer plan");
            continue;
        }
        int components = buffer_components(kind.id, plan.user);
        if (kind.element == Element::kRanks) {
            const auto layer = static_cast<std::size_t>(crypto_layer(kind.id));
            components = plan.crypto_ranks[layer] * (2 + (plan.crypto_data[layer] ? kRankData : 0));
        }
        if (components <= 0 || b.components != components ||
            b.integer != buffer_is_integer(kind.id, plan.user))
            return r.fail("a buffer plan that does not match its buffer's type");
    }
    return true;
}

}  // namespace

std::vector<SampleColumn> sample_columns(const Plan& plan) {
    SampleChannels channels = plan.channels();
    channels.kept = true;
    SampleBlock shape;
    shape.configure(channels, plan);
    std::vector<SampleColumn> columns;
    for (const BufferKind& kind : kBufferKinds) {
        const int c = shape.components(kind.id);
        if (c > 0) columns.push_back({kind.id, c, shape.holds_labels(kind.id)});
    }
    return columns;
}

std::string column_name(BufferId b) {
    if (b == BufferId::kCryptoObject) return "instance";
    if (b == BufferId::kCryptoMaterial) return "material";
    return std::string(buffer_name(b));
}

std::vector<std::uint8_t> encode_file_header() {
    std::vector<std::uint8_t> out(std::begin(kSampleFileMagic), std::end(kSampleFileMagic));
    Writer w{out};
    w.u32(kSampleFileVersion);
    w.u32(0);
    return out;
}

std::vector<std::uint8_t> encode_frame_header(const SampleFrameInfo& info) {
    std::vector<std::uint8_t> out;
    Writer w{out};
    const std::size_t chunk = w.begin_chunk(kFrameTag);
    w.text(info.name);
    w.u32(static_cast<std::uint32_t>(info.width));
    w.u32(static_cast<std::uint32_t>(info.height));
    w.rect(info.window);
    w.i32(info.pad);
    w.i32(info.min_level);
    w.i32(info.max_level);
    write_plan(w, info.plan);
    w.u32(static_cast<std::uint32_t>(info.statements.size()));
    for (const SampleFileStatement& s : info.statements) {
        w.text(s.types);
        w.text(s.format);
        w.text(s.file);
    }
    const std::vector<SampleColumn> columns = sample_columns(info.plan);
    w.u32(static_cast<std::uint32_t>(columns.size()));
    for (const SampleColumn& c : columns) {
        w.u8(static_cast<std::uint32_t>(index_of(c.buffer)));
        w.u8(c.integer ? 1 : 0);
        w.u8(static_cast<std::uint32_t>(c.components));
        w.u8(0);
    }
    w.end_chunk(chunk);
    return out;
}

std::uint32_t encode_tile(const PixelGrid& grid, const SampleBlock& block, const PixelRect& rect,
                          std::vector<std::uint8_t>& out) {
    if (rect.empty()) return 0;
    Writer w{out};
    const std::size_t chunk = w.begin_chunk(kTileTag);
    w.rect(rect);
    std::uint32_t samples = 0;
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x)
            samples += grid.count[grid.index(x, y)];
    w.u32(samples);
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x)
            w.u32(grid.count[grid.index(x, y)]);
    // An unsampled pixel's lattice cell: the corners its `+` values bridge from.
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const std::size_t p = grid.index(x, y);
            if (grid.count[p] != 0) continue;
            const LatticeCell cell = grid.cell.empty() ? LatticeCell{} : grid.cell[p];
            w.i32(cell.x0), w.i32(cell.y0), w.i32(cell.x1), w.i32(cell.y1);
        }
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const std::size_t p = grid.index(x, y);
            for (std::uint32_t k = 0; k < grid.count[p]; ++k) {
                const std::size_t i = grid.begin[p] + k;
                w.f32(block.x(i));
                w.f32(block.y(i));
                w.f32(block.time(i));
                // The block's columns are sample_columns(info.plan): it was configured so.
                for (const BufferKind& kind : kBufferKinds) {
                    const int components = block.components(kind.id);
                    if (components == 0) continue;
                    if (block.holds_labels(kind.id)) {
                        w.u32(block.label(kind.id, i));
                        continue;
                    }
                    const float* v = block.values(kind.id, i);
                    for (int j = 0; j < components; ++j)
                        w.f32(v[j]);
                }
            }
        }
    w.end_chunk(chunk);
    return samples;
}

std::vector<std::uint8_t> encode_frame_end(std::uint32_t tiles, std::uint64_t samples) {
    std::vector<std::uint8_t> out;
    Writer w{out};
    const std::size_t chunk = w.begin_chunk(kEndTag);
    w.u32(tiles);
    w.u64(samples);
    w.end_chunk(chunk);
    return out;
}

namespace {

bool read_frame_header(Reader& r, SampleFrame& f) {
    SampleFrameInfo& info = f.info;
    info.name = r.text();
    info.width = static_cast<int>(r.u32());
    info.height = static_cast<int>(r.u32());
    info.window = r.rect();
    info.pad = r.i32();
    info.min_level = r.i32();
    info.max_level = r.i32();
    if (!r.ok()) return false;
    if (info.width < 1 || info.height < 1 || info.width > (1 << 20) || info.height > (1 << 20))
        return r.fail("a bad image size");
    const PixelRect& w = info.window;
    if (w.x0 < 0 || w.y0 < 0 || w.x1 > info.width || w.y1 > info.height || w.x0 > w.x1 ||
        w.y0 > w.y1)
        return r.fail("a window outside the image");
    if (info.pad < 0 || info.pad > (1 << 16)) return r.fail("a bad padding reach");
    if (!read_plan(r, info.plan)) return false;
    const std::uint32_t statements = r.u32();
    if (statements > r.bytes.size()) return r.fail("a bad statement count");
    for (std::uint32_t k = 0; k < statements && r.ok(); ++k) {
        SampleFileStatement s;
        s.types = r.text();
        s.format = r.text();
        s.file = r.text();
        info.statements.push_back(std::move(s));
    }
    // The columns must be those the plan gives: the records' layout depends on them.
    f.columns = sample_columns(info.plan);
    const std::uint32_t columns = r.u32();
    if (!r.ok()) return false;
    if (columns != f.columns.size()) return r.fail("columns that do not match the plan");
    for (const SampleColumn& c : f.columns) {
        const std::uint8_t buffer = r.u8(), integer = r.u8(), components = r.u8();
        r.u8();
        if (buffer != index_of(c.buffer) || (integer != 0) != c.integer ||
            components != c.components)
            return r.fail("columns that do not match the plan");
    }
    SampleChannels channels = info.plan.channels();
    channels.kept = true;
    f.block.configure(channels, info.plan);
    f.grid.reset(info.window, true);
    return r.ok();
}

bool read_tile(Reader& r, SampleFrame& f) {
    const PixelRect rect = r.rect();
    const std::uint32_t samples = r.u32();
    if (!r.ok()) return false;
    const PixelRect& w = f.info.window;
    if (rect.empty() || rect.x0 < w.x0 || rect.y0 < w.y0 || rect.x1 > w.x1 || rect.y1 > w.y1)
        return r.fail("a tile outside the window");
    std::size_t per_sample = kSampleHead;
    for (const SampleColumn& c : f.columns)
        per_sample += static_cast<std::size_t>(c.components);
    const std::size_t pixels = static_cast<std::size_t>(rect.width()) * rect.height();
    if (!r.need(4 * (pixels + per_sample * samples))) return false;
    std::uint64_t counted = 0;
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const std::size_t p = f.grid.index(x, y);
            if (f.grid.count[p] != 0) return r.fail("a pixel in two tiles");
            f.grid.count[p] = r.u32();
            counted += f.grid.count[p];
        }
    if (counted != samples) return r.fail("pixel counts that do not add up to the tile's samples");
    for (int y = rect.y0; y < rect.y1; ++y)
        for (int x = rect.x0; x < rect.x1; ++x) {
            const std::size_t p = f.grid.index(x, y);
            if (f.grid.count[p] != 0) continue;
            LatticeCell& cell = f.grid.cell[p];
            cell.x0 = r.i32(), cell.y0 = r.i32(), cell.x1 = r.i32(), cell.y1 = r.i32();
            if (cell.x0 < 0 || cell.x0 > cell.x1 || cell.x1 > f.info.width || cell.y0 < 0 ||
                cell.y0 > cell.y1 || cell.y1 > f.info.height)
                return r.fail("a lattice cell outside the image");
        }
    SampleBlock& block = f.block;
    for (int y = rect.y0; y < rect.y1 && r.ok(); ++y)
        for (int x = rect.x0; x < rect.x1 && r.ok(); ++x) {
            const std::size_t p = f.grid.index(x, y);
            const std::uint32_t n = f.grid.count[p];
            if (block.size() + n > std::numeric_limits<std::uint32_t>::max())
                return r.fail("more samples than a frame can index");
            const std::size_t first = block.append(n);
            f.grid.begin[p] = static_cast<std::uint32_t>(first);
            for (std::size_t i = first; i < first + n; ++i) {
                block.x(i) = r.f32();
                block.y(i) = r.f32();
                block.time(i) = r.f32();
                if (!(block.x(i) >= static_cast<float>(x) &&
                      block.x(i) <= static_cast<float>(x + 1) &&
                      block.y(i) >= static_cast<float>(y) &&
                      block.y(i) <= static_cast<float>(y + 1)))
                    return r.fail("a sample outside its pixel");
                for (const SampleColumn& c : f.columns) {
                    if (c.integer) {
                        block.label(c.buffer, i) = r.u32();
                        continue;
                    }
                    float* v = block.values(c.buffer, i);
                    for (int j = 0; j < c.components; ++j)
                        v[j] = r.f32();
                }
            }
        }
    f.samples += samples;
    f.tiles.push_back(rect);
    return r.ok();
}

}  // namespace

std::optional<std::vector<SampleFrame>> parse_sample_file(std::span<const std::uint8_t> bytes,
                                                          const std::string& name,
                                                          std::string& error) {
    Reader r;
    r.bytes = bytes;
    auto failed = [&]() -> std::optional<std::vector<SampleFrame>> {
        error = name + ": offset " + std::to_string(r.failed_at) + ": " + r.failure;
        return std::nullopt;
    };
    if (bytes.size() < 16 ||
        !std::equal(std::begin(kSampleFileMagic), std::end(kSampleFileMagic), bytes.begin())) {
        r.fail("not an fbtrace samples file (no FBSAMPLE signature)");
        return failed();
    }
    r.pos = 8;
    const std::uint32_t version = r.u32();
    r.u32();
    if (version != kSampleFileVersion) {
        r.pos = 8;
        r.fail("version " + std::to_string(version) + ", this fbtrace reads version " +
               std::to_string(kSampleFileVersion));
        return failed();
    }
    std::vector<SampleFrame> frames;
    bool open = false;  // a frame has begun and not ended
    while (r.pos < bytes.size() && r.ok()) {
        const std::size_t at = r.pos;
        if (!r.need(8)) break;
        char tag[4];
        std::memcpy(tag, bytes.data() + r.pos, 4);
        r.pos += 4;
        const std::uint32_t length = r.u32();
        if (!r.need(length)) break;
        const std::size_t end = r.pos + length;
        Reader chunk;
        chunk.bytes = bytes.first(end);
        chunk.pos = r.pos;
        if (std::memcmp(tag, kFrameTag, 4) == 0) {
            if (open) {
                r.pos = at;
                r.fail("a frame without its end");
                break;
            }
            frames.emplace_back();
            open = read_frame_header(chunk, frames.back());
        } else if (std::memcmp(tag, kTileTag, 4) == 0) {
            if (!open) {
                r.pos = at;
                r.fail("a tile outside a frame");
                break;
            }
            read_tile(chunk, frames.back());
        } else if (std::memcmp(tag, kEndTag, 4) == 0) {
            if (!open) {
                r.pos = at;
                r.fail("a frame end outside a frame");
                break;
            }
            const std::uint32_t tiles = chunk.u32();
            const std::uint64_t samples = chunk.u64();
            if (chunk.ok() &&
                (tiles != frames.back().tiles.size() || samples != frames.back().samples))
                chunk.fail("the frame's end counts other tiles or samples than it holds");
            open = false;
        } else {
            r.pos = at;
            r.fail("an unknown chunk");
            break;
        }
        if (!chunk.ok()) {
            r.pos = chunk.failed_at;
            r.fail(chunk.failure);
            break;
        }
        if (chunk.pos != end) {
            r.pos = chunk.pos;
            r.fail("a chunk longer than its contents");
            break;
        }
        r.pos = end;
    }
    if (r.ok() && open) r.fail("the file ends inside a frame (no end chunk)");
    if (!r.ok()) return failed();
    return frames;
}

std::optional<std::vector<SampleFrame>> read_sample_file(const std::filesystem::path& path,
                                                         std::string& error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        error = path.string() + ": cannot open";
        return std::nullopt;
    }
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                          std::istreambuf_iterator<char>());
    if (in.bad()) {
        error = path.string() + ": cannot read";
        return std::nullopt;
    }
    return parse_sample_file(bytes, path.string(), error);
}

FrameBufferSet resolve_samples(const SampleFrame& frame, const Plan& plan) {
    FrameBufferSet out(plan, frame.info.width, frame.info.height);
    const Resolver resolver(plan);
    ResolveScratch scratch;
    for (const PixelRect& tile : frame.tiles)
        resolver.resolve(frame.grid, frame.block, tile, frame.info.pad, out, scratch);
    return out;
}

}  // namespace fbtrace::fb
