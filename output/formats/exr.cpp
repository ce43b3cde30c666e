// OpenEXR (`exr`) through OpenImageIO 2.4 (OpenEXR 3.1): a type list writes several buffers
// into one scanline file, rows top to bottom (lineOrder INCREASING_Y).
//
// Format reference: OpenEXR "Technical Introduction" and "Interpreting Deep Pixels" — the
// standard attributes, channel naming (layer "." channel, R G B A, Z, Y) and the rule that
// colour is premultiplied by alpha (associated); OpenEXR file layout §"Header" (magic
// 76 2F 31 01, version 2, attributes, offset table, chunks; all little-endian).
//
//   item type        channels                       pixel type   metadata key
//   rgba*, rgb*      R G B [A]                      see below    fbtrace/RGBA, fbtrace/RGB
//   a* (s*: a*)      A                              see below    fbtrace/A
//   rgbe             R G B A: the four RGBE bytes   HALF v/255   fbtrace/RGBA
//   z                Z (no hit 0; +inf: `infinite`)  FLOAT        fbtrace/Z
//   n                N.X N.Y N.Z                    FLOAT        fbtrace/N
//   m                motion.X motion.Y motion.Z     FLOAT        fbtrace/motion
//   tag              tag                            UINT         fbtrace/tag
//   coverage         coverage                       FLOAT        fbtrace/coverage
//   fbN              <content>.R ... or <content>   by type      fbtrace/<content>
//   crypto_object    CryptoObject00.R G B A, 01 ... FLOAT        fbtrace/CryptoObject and the
//   (_material,      (Cryptomatte 1.2: id, coverage              Cryptomatte specification's
//    _label)         pairs; `rankdata`: RankNN.*)                cryptomatte/<key>/name ...
//   deep             R G B A Z ZBack id, tag        FLOAT, UINT  fbtrace/deep (a deep scanline
//                                                                file of its own)
//
// Pixel types: `_h` and 8-bit types HALF (8-bit values v/255 round-trip exactly), `_fp` and
// 16-bit types FLOAT (v/65535), labels UINT (exact to 2^32 − 1). Each metadata string reads
// "type=<type>; buffer=<+|-><buffer>; <convention>" and lets our reader restore the type.
// Read back, R G B A quantise to the RGBE bytes written (v/255 is exact in HALF); a bare Y
// (luminance, from other writers) reads as grey colour; a depth of +inf (the statement's
// `infinite`, and how compositors write no hit) reads as fbtrace's no hit, 0.
#include "output/formats/exr.h"

#include <algorithm>
#include <array>
#include <bit>
#include <climits>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include <unistd.h>

#include <OpenImageIO/deepdata.h>

#include "framebuffers/convert.h"
#include "framebuffers/half.h"
#include "output/formats/format_io.h"
#include "output/formats/oiio_common.h"
#include "output/formats/oiio_module.h"
#include "output/formats/oiio_shared.h"

namespace fbtrace::output {
namespace {

using fb::BufferId;
using fb::ComponentType;
using fb::DataTypeId;
using fb::Semantic;

constexpr const char* kPlugin = "openexr";
constexpr std::string_view kMetaPrefix = "fbtrace/";

using exr_naming::join;
using exr_naming::label_of;
using exr_naming::prefix_of;
using exr_naming::suffixes;

/// The file's pixel type of each component type.
OIIO::TypeDesc stored_type(ComponentType c) {
    switch (c) {
        case ComponentType::kU8:
        case ComponentType::kHalf:
            return OIIO::TypeDesc::HALF;
        case ComponentType::kU32:
            return OIIO::TypeDesc::UINT32;
        default:
            return OIIO::TypeDesc::FLOAT;
    }
}

/// The half of v / 255 for every 8-bit value: the conversion of 8-bit images, looked up.
const std::array<std::uint16_t, 256>& half_of_byte() {
    static const std::array<std::uint16_t, 256> kHalves = [] {
        std::array<std::uint16_t, 256> t{};
        for (std::size_t v = 0; v < t.size(); ++v)
            t[v] = fb::float_to_half(static_cast<float>(v) / 255);
        return t;
    }();
    return kHalves;
}

constexpr std::uint32_t kPositiveInfinity = 0x7f800000u;
constexpr std::string_view kNoHitInfinite = "no hit: +inf (the statement's infinite)";

/// Component `c` of row `y` of `im` as the file's pixel type, one value every `stride` bytes
/// from `out`: 8-bit as halves of v / 255, 16-bit as floats of v / 65535, the rest as stored;
/// `infinite`: a depth of 0 (no hit) as +inf.
void put_row(const fb::TypedImage& im, int y, int c, std::uint8_t* out, std::size_t stride,
             bool infinite, std::vector<std::uint32_t>& values) {
    const std::size_t w = static_cast<std::size_t>(im.width);
    values.resize(w);
    gather_channel(im, y, c, 0, w, values.data());
    const ComponentType type = im.component();
    for (std::size_t x = 0; x < w; ++x, out += stride) {
        if (type == ComponentType::kU8 || type == ComponentType::kHalf) {
            const std::uint16_t h = type == ComponentType::kU8
                                        ? half_of_byte()[values[x]]
                                        : static_cast<std::uint16_t>(values[x]);
            std::memcpy(out, &h, 2);
        } else if (type == ComponentType::kU16) {
            const float f = static_cast<float>(values[x]) / 65535;
            std::memcpy(out, &f, 4);
        } else {
            const std::uint32_t v = infinite && values[x] == 0 ? kPositiveInfinity : values[x];
            std::memcpy(out, &v, 4);  // float bits or the label
        }
    }
}

/// Whether the statement's `infinite` turns this layer's no-hit 0 into +inf: the z buffer.
bool infinite_depth(const Layer& l, const WriteOptions& options) {
    return options.infinite_depth && l.buffer == BufferId::kZ &&
           fb::data_type(l.image->type).semantic == Semantic::kDepth;
}

std::string_view convention(const Layer& l) {
    if (fb::is_user_buffer(l.buffer)) return fb::content_meaning(l.content);
    if (l.buffer == BufferId::kRgba)
        return fb::rgba_convention(fb::data_type(l.image->type).semantic);
    return fb::buffer_kind(l.buffer).exr_convention;
}

std::string metadata(const Layer& l, bool infinite) {
    std::string s = "type=";
    s += fb::data_type(fb::canonical_type(l.image->type)).name;  // s_16 is a_16: the same file
    s += "; buffer=";
    s += l.mode == fb::Interp::kInterpolate ? '+' : '-';
    s += fb::buffer_name(l.buffer);
    s += "; ";
    std::string text(convention(l));
    // The depth text ends in its no-hit value; `infinite` writes the other one.
    constexpr std::string_view kZero = "no hit: 0";
    if (infinite && text.ends_with(kZero))
        text.replace(text.size() - kZero.size(), kZero.size(), kNoHitInfinite);
    s += text;
    return s;
}

/// One channel of the file as we group them.
struct Channel {
    std::string name;
    std::string prefix;
    std::string suffix;
    int index;
    OIIO::TypeDesc type;
};

Channel split(const std::string& name, int index, OIIO::TypeDesc type) {
    static const std::array<std::string_view, 5> kBare = {"R", "G", "B", "A", "Y"};
    const std::size_t dot = name.rfind('.');
    if (dot != std::string::npos)
        return {name, name.substr(0, dot), name.substr(dot + 1), index, type};
    if (std::find(kBare.begin(), kBare.end(), name) != kBare.end())
        return {name, "", name, index, type};
    return {name, name, "", index, type};
}

/// The type of a group of channels, from our metadata if it fits, else from the channels.
std::optional<DataTypeId> group_type(const std::string& prefix, const std::vector<Channel>& ch,
                                     const std::string& meta) {
    const std::size_t at = meta.find("type=");
    if (at != std::string::npos) {
        const std::string name = meta.substr(at + 5, meta.find(';', at) - at - 5);
        const std::optional<DataTypeId> t = fb::find_data_type(name);
        if (t && static_cast<std::size_t>(fb::data_type(*t).components) == ch.size())
            return fb::canonical_type(*t);
    }
    const bool half = ch.front().type == OIIO::TypeDesc::HALF;
    std::string s;
    for (const Channel& c : ch)
        s += c.suffix;
    if (s == "RGBA") return half ? DataTypeId::kRgbaH : DataTypeId::kRgbaFp;
    if (s == "RGB") return half ? DataTypeId::kRgbH : DataTypeId::kRgbFp;
    // Motion: ours (motion.X ...), and a Cryptomatte rank's (CryptoObjectRank00.motion.X ...).
    if (s == "XYZ")
        return prefix == "motion" || prefix.ends_with(".motion") ? DataTypeId::kM : DataTypeId::kN;
    if (s == "Z" && ch.size() == 1) return DataTypeId::kZ;  // a Cryptomatte rank's depth
    if (s == "A") return DataTypeId::kAFp;
    if (s == "Y") return half ? DataTypeId::kRgbH : DataTypeId::kRgbFp;  // grey: Y read thrice
    // Raster motion (Nuke's forward and backward u v, Blender's Vector X Y Z W): four floats.
    if (s == "uvuv" || (s == "XYZW" && prefix == "Vector"))
        return half ? DataTypeId::kRgbaH : DataTypeId::kRgbaFp;
    if (s.empty() && ch.size() == 1) {
        if (ch.front().type == OIIO::TypeDesc::UINT32 || ch.front().type == OIIO::TypeDesc::UINT)
            return DataTypeId::kTag;
        if (prefix == "Z") return DataTypeId::kZ;
        if (prefix == "coverage") return DataTypeId::kCoverage;
        return DataTypeId::kAFp;
    }
    return std::nullopt;
}

/// Reads the channels of one layer into an image of `type`.
bool read_layer(OIIO::ImageInput& in, const std::vector<Channel>& ch, DataTypeId type,
                fb::TypedImage& out) {
    const OIIO::ImageSpec& spec = in.spec();
    out.allocate(type, spec.width, spec.height, static_cast<int>(ch.size()));
    const ComponentType c = out.component();
    const OIIO::TypeDesc read_as = c == ComponentType::kU32    ? OIIO::TypeDesc::UINT32
                                   : c == ComponentType::kHalf ? OIIO::TypeDesc::HALF
                                                               : OIIO::TypeDesc::FLOAT;
    std::vector<std::uint8_t> plane(static_cast<std::size_t>(spec.width) * spec.height *
                                    read_as.size());
    for (std::size_t k = 0; k < ch.size(); ++k) {
        if (!oiio::read_rows(in, ch[k].index, ch[k].index + 1, read_as, spec.width, spec.height,
                             plane.data()))
            return false;
        const int comp = static_cast<int>(k);
        for (int y = 0; y < spec.height; ++y)
            for (int x = 0; x < spec.width; ++x) {
                const std::size_t i = static_cast<std::size_t>(y) * spec.width + x;
                if (c == ComponentType::kU8 || c == ComponentType::kU16) {
                    float f;
                    std::memcpy(&f, &plane[4 * i], 4);
                    out.set_uint(x, y, comp,
                                 fb::quantize(f, c == ComponentType::kU8 ? 255 : 65535));
                } else if (c == ComponentType::kHalf) {
                    std::uint16_t h;
                    std::memcpy(&h, &plane[2 * i], 2);
                    out.set_uint(x, y, comp, h);
                } else {
                    std::uint32_t v;
                    std::memcpy(&v, &plane[4 * i], 4);
                    // No hit is +inf in compositors' depth (and in our `infinite` files),
                    // 0 in fbtrace's z buffer.
                    if (type == DataTypeId::kZ && v == kPositiveInfinity) v = 0;
                    out.set_uint(x, y, comp, v);
                }
            }
    }
    return true;
}

/// OpenImageIO's `compression` value for a statement's `compress` mode. The default is PIZ:
/// lossless like zip, with smaller files of render data and about half zip's time
/// (fbbench --compress). zip and zips use zlib level 3: about half the time of OpenEXR's
/// default level 4 for a file 2-3% larger; the header still says zip, and the values are the
/// same.
std::string oiio_compression(const std::string& mode) {
    static const std::map<std::string, std::string, std::less<>> kLevels = {
        {"", "piz"}, {"zip", "zip:3"}, {"zips", "zips:3"}};
    const auto it = kLevels.find(mode);
    return it == kLevels.end() ? mode : it->second;
}

/// The Cryptomatte specification's header attributes of one layer: cryptomatte/<key>/name,
/// hash, conversion and the manifest of every name the layer can hold.
void cryptomatte_metadata(const Layer& l, const WriteOptions& options, OIIO::ImageSpec& spec) {
    const std::string name(fb::buffer_kind(l.buffer).exr_layer);
    const std::string key = "cryptomatte/" + fb::crypto_key(name) + "/";
    spec.attribute(key + "name", name);
    spec.attribute(key + "hash", "MurmurHash3_32");
    spec.attribute(key + "conversion", "uint32_to_float32");
    static const fb::CryptoNames kNone;
    const fb::CryptoNames& names =
        options.crypto ? (*options.crypto)[static_cast<std::size_t>(fb::crypto_layer(l.buffer))]
                       : kNone;
    spec.attribute(key + "manifest", fb::crypto_manifest(names));
}

/// A deep scanline file of the deep buffer (plan.h's layout): R G B A Z ZBack id as FLOAT,
/// tag as UINT, one deep sample per record. Deep OpenEXR compresses with none, rle, zips or zip
/// (zips unless the statement says).
bool write_deep_exr(const Layer& l, const WriteOptions& options, ByteSink& sink) {
    const fb::TypedImage& im = *l.image;
    const int stride = im.components();
    if (stride != fb::kDeepComponents) {
        sink.fail("internal error: a deep image of " + std::to_string(stride) + " components");
        return false;
    }
    const std::string compress = options.compress.empty() ? "zips" : options.compress;
    if (compress != "none" && compress != "rle" && compress != "zips" && compress != "zip") {
        sink.fail("a deep exr compresses with none, rle, zips or zip, not \"" + compress + "\"");
        return false;
    }
    const std::vector<std::string> names = exr_channel_names(BufferId::kDeep, im.type, l.content);
    OIIO::ImageSpec spec(im.width, im.height, static_cast<int>(names.size()),
                         OIIO::TypeDesc::FLOAT);
    spec.deep = true;
    spec.channelnames = names;
    spec.channelformats.assign(names.size(), OIIO::TypeDesc::FLOAT);
    spec.channelformats.back() = OIIO::TypeDesc::UINT32;  // tag
    spec.alpha_channel = 3;
    spec.z_channel = 4;
    spec.attribute("compression", oiio_compression(compress));
    spec.attribute("DateTime", "");
    spec.attribute(std::string(kMetaPrefix) + "deep", metadata(l, false));
    OIIO::DeepData deep;
    deep.init(spec);
    const auto width = static_cast<std::size_t>(im.width);
    const auto pixel_at = [&](std::size_t row, std::size_t x) {  // the file's row 0 is the top
        const std::size_t y = static_cast<std::size_t>(im.height) - 1 - row;
        return reinterpret_cast<const float*>(im.bytes.data()) + (y * width + x) * stride;
    };
    std::vector<unsigned int> counts(width * static_cast<std::size_t>(im.height));
    for (std::size_t p = 0; p < counts.size(); ++p)
        counts[p] = static_cast<unsigned int>(pixel_at(p / width, p % width)[0]);
    deep.set_all_samples(counts);
    for (std::size_t p = 0; p < counts.size(); ++p) {
        const float* px = pixel_at(p / width, p % width);
        for (unsigned int k = 0; k < counts[p]; ++k) {
            const float* r = px + 1 + k * fb::kDeepRecord;
            const auto pixel = static_cast<int64_t>(p);
            const int sample = static_cast<int>(k);
            for (int c = 0; c < 7; ++c)
                deep.set_deep_value(pixel, c, sample, r[c]);
            deep.set_deep_value(pixel, 7, sample, std::bit_cast<std::uint32_t>(r[7]));
        }
    }
    // OpenImageIO 2.4 writes deep OpenEXR to a file only (through an IOProxy it writes no
    // bytes): a private temporary file, whose bytes then go to the sink like any writer's.
    std::error_code ec;
    const std::filesystem::path tmp =
        std::filesystem::temp_directory_path(ec) /
        ("fbtrace-deep-" + std::to_string(::getpid()) + "-" +
         std::to_string(reinterpret_cast<std::uintptr_t>(&deep)) + ".exr");
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(kPlugin);
    bool written =
        out && out->open(tmp.string(), spec) && out->write_deep_image(deep) && out->close();
    const std::string why = out ? out->geterror() : OIIO::geterror();
    out.reset();
    std::vector<std::uint8_t> bytes;
    if (written) {
        std::ifstream in(tmp, std::ios::binary | std::ios::ate);
        const std::streamoff size = in ? static_cast<std::streamoff>(in.tellg()) : -1;
        written = size > 0;
        if (written) {
            bytes.resize(static_cast<std::size_t>(size));
            in.seekg(0);
            written = static_cast<bool>(in.read(reinterpret_cast<char*>(bytes.data()), size));
        }
    }
    std::filesystem::remove(tmp, ec);
    if (!written || bytes.empty()) {
        sink.fail("cannot write a deep exr: " + (why.empty() ? tmp.string() : why));
        return false;
    }
    sink.put_bytes(bytes.data(), bytes.size());
    return sink.ok();
}

constexpr std::string_view kRankDataText =
    "per rank r of the layer, its id's values, weighted as its coverage: <Layer>Rank<rr>.Z the "
    "mean depth (as z), .N.X .N.Y .N.Z the mean normal renormalised (world space), .motion.X "
    ".motion.Y .motion.Z the mean motion over the shutter (world space, as m); unused ranks 0";

/// The channels of one layer: exr_channel_names(), and after a Cryptomatte's pairs, with
/// `rankdata`, <Layer>Rank00.Z .N.X .N.Y .N.Z .motion.X .motion.Y .motion.Z, Rank01 ...
std::vector<std::string> layer_channels(const Layer& l, const WriteOptions& options) {
    const int components = l.image->components();
    if (!fb::is_cryptomatte(l.buffer) || !options.rank_data)
        return exr_channel_names(l.buffer, l.image->type, l.content, components);
    const int ranks = components / (2 + fb::kRankData);
    std::vector<std::string> names =
        exr_channel_names(l.buffer, l.image->type, l.content, 2 * ranks);
    const std::string layer(fb::buffer_kind(l.buffer).exr_layer);
    for (int r = 0; r < ranks; ++r) {
        const std::string rank = layer + "Rank" + (r < 10 ? "0" : "") + std::to_string(r) + ".";
        for (const char* c : {"Z", "N.X", "N.Y", "N.Z", "motion.X", "motion.Y", "motion.Z"})
            names.push_back(rank + c);
    }
    return names;
}

bool write_exr_layers(std::span<const Layer> layers, const WriteOptions& options, ByteSink& sink) {
    if (layers.empty() || !layers.front().image) {
        sink.fail("internal error: no layer to write");
        return false;
    }
    if (layers.front().buffer == BufferId::kDeep)
        return write_deep_exr(layers.front(), options, sink);
    const int width = layers.front().image->width;
    const int height = layers.front().image->height;
    if (width < 1 || height < 1) {
        sink.fail("cannot write an empty image as \"exr\"");
        return false;
    }
    // Channel by channel: which layer and component, its pixel type and place in a pixel.
    struct Out {
        const Layer* layer;
        int component;
        OIIO::TypeDesc type;
        std::size_t offset;
    };
    std::vector<Out> outs;
    OIIO::ImageSpec spec(width, height, 0, OIIO::TypeDesc::FLOAT);
    spec.alpha_channel = -1;
    spec.z_channel = -1;
    std::size_t pixel_bytes = 0;
    for (const Layer& l : layers) {
        if (!l.image || l.image->width != width || l.image->height != height) {
            sink.fail("internal error: the layers of one exr file differ in size");
            return false;
        }
        const std::vector<std::string> names = layer_channels(l, options);
        const OIIO::TypeDesc t = stored_type(l.image->component());
        for (std::size_t c = 0; c < names.size(); ++c) {
            if (names[c] == "A" && l.buffer == BufferId::kRgba) spec.alpha_channel = spec.nchannels;
            if (names[c] == "Z") spec.z_channel = spec.nchannels;
            spec.channelnames.push_back(names[c]);
            spec.channelformats.push_back(t);
            ++spec.nchannels;
            outs.push_back({&l, static_cast<int>(c), t, pixel_bytes});
            pixel_bytes += t.size();
        }
        std::vector<std::string> suffix = suffixes(l.image->type, l.buffer == BufferId::kRgba);
        std::string key(kMetaPrefix);
        key += label_of(prefix_of(l.buffer, l.content), suffix);
        spec.attribute(key, metadata(l, infinite_depth(l, options)));
        if (fb::is_cryptomatte(l.buffer)) cryptomatte_metadata(l, options, spec);
        if (fb::is_cryptomatte(l.buffer) && options.rank_data)
            spec.attribute(key + "Rank", std::string(kRankDataText));
    }
    spec.attribute("compression", oiio_compression(options.compress));
    spec.attribute("DateTime", "");
    // Pixels interleaved in the file's types, top row first.
    std::vector<std::uint8_t> data(static_cast<std::size_t>(width) * height * pixel_bytes);
    std::vector<std::uint32_t> values;
    for (int row = 0; row < height; ++row) {
        const int y = height - 1 - row;
        std::uint8_t* line = data.data() + static_cast<std::size_t>(row) * width * pixel_bytes;
        for (const Out& o : outs)
            put_row(*o.layer->image, y, o.component, line + o.offset, pixel_bytes,
                    infinite_depth(*o.layer, options), values);
    }
    return oiio::write_memory(
        kPlugin, spec,
        [&](OIIO::ImageOutput& out) {
            return out.write_image(OIIO::TypeDesc::UNKNOWN, data.data());
        },
        sink);
}

bool write_exr(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink) {
    Layer layer;
    layer.buffer = fb::data_type(image.type).buffer;
    layer.mode = fb::buffer_kind(layer.buffer).default_mode;
    layer.image = &image;
    return write_exr_layers(std::span<const Layer>(&layer, 1), options, sink);
}

}  // namespace

/// A deep file as the deep type: per pixel its count and records, channels by name (R G B A Z
/// from any writer; ZBack, id and tag when there: else Z, 0, 0). At most kDeepSurfaces samples
/// a pixel.
std::optional<std::vector<ExrLayer>> read_deep_exr(OIIO::ImageInput& in, const std::string& path,
                                                   std::string& error) {
    const OIIO::ImageSpec& spec = in.spec();
    OIIO::DeepData deep;
    if (!in.read_native_deep_image(0, 0, deep)) {
        error = oiio::read_error(path, in.geterror());
        return std::nullopt;
    }
    std::array<int, fb::kDeepRecord> from{};
    constexpr std::array<const char*, fb::kDeepRecord> kNames = {"R", "G",     "B",  "A",
                                                                 "Z", "ZBack", "id", "tag"};
    for (int c = 0; c < fb::kDeepRecord; ++c) {
        from[static_cast<std::size_t>(c)] = spec.channelindex(kNames[static_cast<std::size_t>(c)]);
        if (c < 5 && from[static_cast<std::size_t>(c)] < 0) {
            error = oiio::read_error(path,
                                     std::string("deep image without a ") + kNames[c] + " channel");
            return std::nullopt;
        }
    }
    ExrLayer layer;
    layer.label = "deep";
    for (int c = 0; c < spec.nchannels; ++c)
        layer.channels.push_back(spec.channelnames[static_cast<std::size_t>(c)]);
    layer.convention = spec.get_string_attribute(std::string(kMetaPrefix) + "deep");
    fb::TypedImage& im = layer.image;
    im.allocate(DataTypeId::kDeep, spec.width, spec.height, fb::kDeepComponents);
    auto* values = reinterpret_cast<float*>(im.bytes.data());
    for (int y = 0; y < spec.height; ++y)
        for (int x = 0; x < spec.width; ++x) {
            const int64_t p = static_cast<int64_t>(y) * spec.width + x;
            const int n = deep.samples(p);
            if (n > fb::kDeepSurfaces) {
                error = oiio::read_error(
                    path, "pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") holds " +
                              std::to_string(n) + " deep samples; fbtrace reads at most " +
                              std::to_string(fb::kDeepSurfaces));
                return std::nullopt;
            }
            float* out = values + (static_cast<std::size_t>(spec.height - 1 - y) * spec.width +
                                   static_cast<std::size_t>(x)) *
                                      fb::kDeepComponents;
            out[0] = static_cast<float>(n);
            for (int k = 0; k < n; ++k) {
                float* r = out + 1 + k * fb::kDeepRecord;
                for (int c = 0; c < 7; ++c) {
                    const int ch = from[static_cast<std::size_t>(c)];
                    r[c] = ch >= 0 ? deep.deep_value(p, ch, k) : c == 5 ? r[4] : 0.0f;
                }
                r[7] = std::bit_cast<float>(from[7] >= 0 ? deep.deep_value_uint(p, from[7], k)
                                                         : std::uint32_t{0});
            }
        }
    std::vector<ExrLayer> layers;
    layers.push_back(std::move(layer));
    return layers;
}

std::optional<std::vector<ExrLayer>> read_exr_layers(std::span<const std::uint8_t> bytes,
                                                     const std::string& path, std::string& error) {
    std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
    std::unique_ptr<OIIO::ImageInput> in = oiio::open_memory(kPlugin, bytes, path, proxy, error);
    if (!in) return std::nullopt;
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.deep) return read_deep_exr(*in, path, error);
    // Group the channels by prefix, in the order the prefixes first appear; the bare colour
    // channels R G B (A) form one group, a bare A or Y without colour its own.
    std::vector<std::string> order;
    std::map<std::string, std::vector<Channel>> groups;
    for (int i = 0; i < spec.nchannels; ++i) {
        Channel c = split(spec.channelnames[static_cast<std::size_t>(i)], i, spec.channelformat(i));
        std::string key = c.prefix;
        if (key.empty() && (c.suffix == "Y" || c.suffix == "A")) key = "\x01" + c.suffix;
        if (!groups.count(key)) order.push_back(key);
        groups[key].push_back(c);
    }
    // Bare A belongs to the colour when there is one.
    if (groups.count("") && groups.count("\x01"
                                         "A")) {
        groups[""].push_back(groups["\x01"
                                    "A"]
                                 .front());
        groups.erase(
            "\x01"
            "A");
        order.erase(std::find(order.begin(), order.end(),
                              "\x01"
                              "A"));
    }
    // Nuke's motion channels are two prefixes, forward and backward: one layer of four, in
    // that order, as fbtrace's raster_motion writes them.
    constexpr std::string_view kMotionKey = "\x02motion";
    const auto uv = [&](const std::string& prefix) {
        const auto it = groups.find(prefix);
        return it != groups.end() && it->second.size() == 2 &&
               ((it->second[0].suffix == "u" && it->second[1].suffix == "v") ||
                (it->second[0].suffix == "v" && it->second[1].suffix == "u"));
    };
    if (uv("forward") && uv("backward")) {
        std::vector<Channel> motion;
        for (const char* prefix : {"forward", "backward"}) {
            std::vector<Channel>& g = groups[prefix];
            if (g[0].suffix == "v") std::swap(g[0], g[1]);
            motion.insert(motion.end(), g.begin(), g.end());
            groups.erase(prefix);
        }
        const auto first = std::find_if(order.begin(), order.end(), [](const std::string& k) {
            return k == "forward" || k == "backward";
        });
        *first = std::string(kMotionKey);
        order.erase(
            std::remove_if(order.begin(), order.end(),
                           [](const std::string& k) { return k == "forward" || k == "backward"; }),
            order.end());
        groups[std::string(kMotionKey)] = std::move(motion);
    }
    static const std::string kOrder = "RGBAXYZ";
    const auto by_suffix = [](const Channel& a, const Channel& b) {
        return kOrder.find(a.suffix) < kOrder.find(b.suffix);
    };
    // A Cryptomatte layer N (metadata cryptomatte/<key>/name = N) is the groups N00, N01, ...:
    // one layer of all their ranks, in that order.
    constexpr std::string_view kCryptoKey = "\x03";
    std::map<std::string, DataTypeId> crypto_types;
    for (const OIIO::ParamValue& p : spec.extra_attribs) {
        const std::string attr = p.name().string();
        if (!attr.starts_with("cryptomatte/") || !attr.ends_with("/name")) continue;
        const std::string name = spec.get_string_attribute(attr);
        std::vector<Channel> ranks;
        std::size_t first = order.size();
        for (int n = 0; n < 100; ++n) {
            const std::string prefix = name + (n < 10 ? "0" : "") + std::to_string(n);
            const auto it = groups.find(prefix);
            if (it == groups.end()) break;
            std::stable_sort(it->second.begin(), it->second.end(), by_suffix);
            ranks.insert(ranks.end(), it->second.begin(), it->second.end());
            const auto at = std::find(order.begin(), order.end(), prefix);
            first = std::min(first, static_cast<std::size_t>(at - order.begin()));
            order.erase(at);
            groups.erase(it);
        }
        if (ranks.empty() || ranks.size() % 2 != 0) continue;
        const std::string key = std::string(kCryptoKey) + name;
        order.insert(order.begin() + static_cast<std::ptrdiff_t>(std::min(first, order.size())),
                     key);
        groups[key] = std::move(ranks);
        // Ours by name; anyone else's (CryptoAsset, a view layer's) as generic object ranks.
        crypto_types[key] = name == "CryptoMaterial" ? DataTypeId::kCryptoMaterial
                            : name == "CryptoLabel"  ? DataTypeId::kCryptoLabel
                                                     : DataTypeId::kCryptoObject;
    }
    std::vector<ExrLayer> layers;
    for (const std::string& key : order) {
        std::vector<Channel>& ch = groups[key];
        const bool crypto = key.starts_with(kCryptoKey);
        if (!crypto) std::stable_sort(ch.begin(), ch.end(), by_suffix);
        ExrLayer layer;
        std::vector<std::string> suffix;
        for (const Channel& c : ch) {
            suffix.push_back(c.suffix);
            layer.channels.push_back(c.name);
        }
        layer.label = crypto ? key.substr(kCryptoKey.size()) : label_of(ch.front().prefix, suffix);
        // The raster motion layers are named by their content, as their metadata is.
        if (key == kMotionKey) layer.label = "raster_motion";
        if (ch.front().prefix == "Vector" && ch.size() == 4) layer.label = "blender_vector";
        std::string meta_key(kMetaPrefix);
        meta_key += layer.label;
        layer.convention = spec.get_string_attribute(meta_key);
        const std::optional<DataTypeId> type =
            crypto ? crypto_types[key] : group_type(ch.front().prefix, ch, layer.convention);
        if (!type) continue;  // a channel set we have no type for
        // A lone Y is grey: its one channel feeds R, G and B.
        std::vector<Channel> from = ch;
        const int components = fb::data_type(*type).components;
        if (components > 0) from.resize(static_cast<std::size_t>(components), ch.front());
        if (!read_layer(*in, from, *type, layer.image)) {
            error = oiio::read_error(path, in->geterror());
            return std::nullopt;
        }
        layers.push_back(std::move(layer));
    }
    if (layers.empty()) {
        error = oiio::read_error(path, "no channel set fbtrace can read");
        return std::nullopt;
    }
    // The colour first.
    std::stable_partition(layers.begin(), layers.end(),
                          [](const ExrLayer& l) { return l.label == "RGBA" || l.label == "RGB"; });
    return layers;
}

std::optional<fb::TypedImage> read_exr(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error) {
    std::optional<std::vector<ExrLayer>> layers = read_exr_layers(bytes, path, error);
    if (!layers) return std::nullopt;
    return std::move(layers->front().image);
}

std::optional<FileLayout> exr_layout(std::span<const std::uint8_t> bytes) {
    if (!sniff_exr(bytes)) return std::nullopt;
    const std::optional<OIIO::ImageSpec> spec = oiio::read_spec(kPlugin, bytes);
    if (!spec) return std::nullopt;
    // OpenEXR lineOrder: INCREASING_Y stores the top row (lowest y) first; RANDOM_Y is for tiles.
    const std::string order = spec->get_string_attribute("openexr:lineOrder", "increasingY");
    const LineOrder line_order = order == "increasingY"   ? LineOrder::kTopDown
                                 : order == "decreasingY" ? LineOrder::kBottomUp
                                                          : LineOrder::kUnstated;
    if (line_order == LineOrder::kUnstated) return std::nullopt;
    std::string compression = spec->get_string_attribute("compression", "none");
    if (compression == "none") compression = "--";
    return FileLayout{line_order, compression};
}

void add_exr_entries(OiioModule& m) {
    m.write_exr = write_exr;
    m.write_exr_layers = write_exr_layers;
    m.read_exr = read_exr;
    m.read_exr_layers = read_exr_layers;
    m.exr_layout = exr_layout;
}

}  // namespace fbtrace::output
