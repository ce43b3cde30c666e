// The format registry: every file format fbtrace writes, one row each, stated in the format's own
// source file and listed in formats.def (DESIGN.md).
#pragma once

#include <array>
#include <climits>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "framebuffers/plan.h"
#include "framebuffers/typed_image.h"
#include "output/byte_sink.h"

namespace fbtrace::output {

/// Options of a file output statement that some formats honour.
struct WriteOptions {
    std::optional<int> quality;   // jpg: 1..100 (default 90)
    std::string compress;         // exr: one of the format's compress_modes ("" = its default)
    bool premultiplied = true;    // colour in the image is premultiplied by alpha (tif, tga say so)
    bool pyramid = false;         // map: also store the pyramid levels
    std::optional<double> dpi;    // `dpi`: pixels per inch, for formats that store it
    bool infinite_depth = false;  // `infinite`: the z buffer's no-hit 0 written as +inf (exr)
    /// The names and ids of the Cryptomatte layers (fb::Plan::crypto), for the manifests.
    const std::array<fb::CryptoNames, 3>* crypto = nullptr;
    bool rank_data = false;  // `rankdata`: Cryptomatte images end in kRankData values per rank
};

/// How a format stores colour against alpha; the executor converts accordingly.
enum class AlphaStore : std::uint8_t {
    kOption,        // as the options block's `premultiply` says, recorded in the file if it can
    kAssociated,    // always premultiplied, whatever `premultiply` says (OpenEXR's rule)
    kUnassociated,  // always straight (the PNG specification's rule)
};

/// The order of the rows a file stores (SPEC.md §5: mental images files go bottom to top).
enum class LineOrder : std::uint8_t {
    kUnstated,  // a registry row that forgot to say (the registry test refuses it)
    kBottomUp,  // the first row stored is the image's bottom row
    kTopDown,   // the first row stored is the image's top row
    kNone,      // no rows stored: null writes nothing, picture has no published layout
};

/// "bottom-to-top", "top-to-bottom", "none" (or "unstated").
std::string_view line_order_name(LineOrder order);

/// What OpenImageIO does for a format. Its code lives in libfbtrace_oiio.so, which the
/// registry loads the first time such a path runs (oiio_module.h); nothing else maps it.
enum class OiioUse : std::uint8_t {
    kNone,   // fbtrace's own code writes and reads the files
    kReads,  // fbtrace writes the files, OpenImageIO reads them (tga, bmp)
    kAll,    // OpenImageIO writes and reads the files (jpg, tif, tifu, hdr, ppm, png, exr)
};

/// What a file's header says about its layout, where a format lets files differ.
struct FileLayout {
    LineOrder line_order = LineOrder::kUnstated;
    std::string compression;  // "--" for none, else the header's name for it
};

/// One image of a file that holds several (an OpenEXR layer), as read back.
struct ImageLayer {
    std::string label;                  // "RGBA", "Z", "N", "motion", "tag", "albedo", ...
    std::vector<std::string> channels;  // the file's channel names, in component order
    std::string convention;             // our metadata for it ("" in files from elsewhere)
    fb::TypedImage image;
};

/// One item of a multi-type statement, converted to its type, with what it holds.
struct Layer {
    fb::BufferId buffer = fb::BufferId::kRgba;
    fb::Interp mode = fb::Interp::kInterpolate;
    fb::UserContent content = fb::UserContent::kMaterial;  // user buffers only
    const fb::TypedImage* image = nullptr;
};

/// Writes `image` (already converted to one of the format's types) to `sink`.
/// Returns false with a message in `sink.fail()` on any problem.
using WriteFn = bool (*)(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink);

/// Reads a whole file's bytes. On failure returns nullopt and sets `error` to
/// "path: offset N: what is wrong".
using ReadFn = std::optional<fb::TypedImage> (*)(std::span<const std::uint8_t> bytes,
                                                 const std::string& path, std::string& error);

/// Cheap test of a file's first bytes: does this format's reader recognise it?
using SniffFn = bool (*)(std::span<const std::uint8_t> head);

/// Writes several converted buffers into one file (multi_type formats).
using WriteLayersFn = bool (*)(std::span<const Layer> layers, const WriteOptions& options,
                               ByteSink& sink);

/// The channel names a multi_type format gives one item ("R" "G" "B" "A", "Z", "N.X" ...);
/// two items of one statement must not share a channel. `components`: the item's, for the
/// types whose count is the image's own (Cryptomatte: 2 x ranks); ignored by the others.
using ChannelNamesFn = std::vector<std::string> (*)(fb::BufferId buffer, fb::DataTypeId type,
                                                    fb::UserContent content, int components);

/// Reads every image of a multi_type file; nullopt with "path: offset N: …" on failure.
using ReadLayersFn = std::optional<std::vector<ImageLayer>> (*)(std::span<const std::uint8_t> bytes,
                                                                const std::string& path,
                                                                std::string& error);

/// The layout a file states in its header (line order, compression); nullopt if the bytes
/// do not say (then the registry row's values hold).
using LayoutFn = std::optional<FileLayout> (*)(std::span<const std::uint8_t> bytes);

/// Size limits beyond max_dimension (a file-size field, say): false with `why` set if a
/// width × height image of `type` cannot be stored.
using FitsFn = bool (*)(int width, int height, fb::DataTypeId type, std::string& why);

/// How far a lossy format's files may differ from what was written (0 and 0: lossless).
struct LossyTolerance {
    int max_difference = 0;      // largest difference of one 8-bit component (jpg: 3)
    double mean_difference = 0;  // mean difference over the image (Quantel's 4:2:2 chroma: 2)
};

/// One registry row: everything about a format, stated once. Each format's source file
/// defines its rows (`const FormatDesc& sgi_format()`); formats.def lists them in order.
struct FormatDesc {
    std::string_view keyword;  // exactly as mental ray spells it
    std::vector<std::string_view> extensions;
    std::vector<fb::DataTypeId> types;  // accepted types, the default first
    std::string_view compression;       // as in the seed's table: "RLE", "--", "JPEG", ...
    LineOrder line_order = LineOrder::kUnstated;  // the rows' order in the files fbtrace writes
    std::string_view description;
    int max_dimension = INT_MAX;  // largest width or height the header can hold
    WriteFn encode = nullptr;     // the writer; callers go through write(), which checks first
    ReadFn read = nullptr;        // nullptr if fbtrace cannot read the format
    SniffFn sniff = nullptr;      // the content signature; nullptr if the files have none
    bool multi_type = false;      // one file holds several types of a type list (then write_layers)
    AlphaStore alpha = AlphaStore::kOption;
    std::vector<std::string_view> compress_modes = {};  // accepted `compress` keywords
    WriteLayersFn encode_layers = nullptr;              // multi_type formats: see write_layers()
    ChannelNamesFn channel_names = nullptr;             // multi_type formats
    FitsFn fits = nullptr;                              // nullptr: max_dimension only
    bool takes_quality = false;                         // `quality` means something (jpg)
    ReadLayersFn read_layers = nullptr;                 // multi_type formats: every image
    LayoutFn layout = nullptr;   // formats whose files may state another layout than ours
    bool library_bytes = false;  // OpenImageIO writes the bytes: they may change with its version
    std::pair<int, int> frame_size = {0, 0};  // the only size a format holds (Quantel), or 0 x 0
    bool lasting = true;  // false: writes nothing, the writer runs on a memory sink (null)
    // multi_type formats whose file holds one item of `types` and, beside it, at most one item
    // of each of these (iff: the colour and a ZBUF depth); empty: any items (exr).
    std::vector<fb::DataTypeId> beside_types = {};
    bool takes_dpi = false;       // the files store a resolution (`dpi`): tif, tifu, png, jpg, bmp
    bool takes_infinite = false;  // `infinite` writes no-hit depth as +inf (exr)
    bool library_reads = false;   // OpenImageIO decodes the files: the reader is not ours
    LossyTolerance lossy = {};    // how far read-back pixels may differ from the written ones
    // The format of the file of the same name that must lie beside one of ours for the reader
    // (Zpic: its size comes from the "pic" beside it); empty if none.
    std::string_view sidecar = {};

    /// Refuses an image of a type the row does not accept ("format "kw" cannot hold type "t"
    /// (accepted: ...)"), else runs the format's writer. Every write goes through here.
    bool write(const fb::TypedImage& image, const WriteOptions& options, ByteSink& sink) const;
    /// The same for the items of one multi_type file: each of `types` or of `beside_types`.
    bool write_layers(std::span<const Layer> layers, const WriteOptions& options,
                      ByteSink& sink) const;
};

/// Every registered format, in the order of the seed's table.
std::span<const FormatDesc> formats();
/// The row for a keyword (case-sensitive, as mental ray), or nullptr.
const FormatDesc* find_format(std::string_view keyword);
/// The row whose extensions include `path`'s (case-insensitive: "a.RLA" is rla), or nullptr.
const FormatDesc* find_format_by_extension(const std::string& path);
/// Every type of mental ray's table but the seed's synonyms (s, s_16, s_fp), in the data-type
/// table's order: the types of formats that take any (map, null; accepts() takes the synonyms
/// too). fbtrace's Cryptomatte and deep types are not among them: only exr holds them.
std::vector<fb::DataTypeId> every_type();
/// The default type of a format (the first accepted one).
fb::DataTypeId default_type(const FormatDesc& f);
/// True if `f` accepts `t` as a file's item (s, s_16, s_fp wherever a, a_16, a_fp are).
bool accepts(const FormatDesc& f, fb::DataTypeId t);
/// True if `t` is one of `f`'s beside_types: an item only next to an accepted one (iff's z).
bool holds_beside(const FormatDesc& f, fb::DataTypeId t);
/// "rgba, rgba_16, rgba_fp": the accepted types, for messages (and the beside types, if any:
/// "rgb, rgba; z beside one of them").
std::string accepted_list(const FormatDesc& f);
/// "exr, iff": the formats that hold several types in one file (multi_type rows), in order.
std::string multi_type_formats();

/// The format that can read a file: by content first, then by extension; nullptr if none.
const FormatDesc* detect_format(std::span<const std::uint8_t> head, const std::string& path);

/// Which of `f`'s paths load libfbtrace_oiio.so: what library_bytes and library_reads say.
OiioUse oiio_use(const FormatDesc& f);

/// The layout of a file of format `f` with these bytes: what its header says where `f` has a
/// LayoutFn and the header says it, else the row's line order and compression.
FileLayout file_layout(const FormatDesc& f, std::span<const std::uint8_t> bytes);

/// Can `f` hold a width × height image of `type`? False with a message naming the limit.
bool fits_size(const FormatDesc& f, int width, int height, fb::DataTypeId type, std::string& why);

/// The table as `fbtrace --list-formats` prints it.
std::string format_table();

}  // namespace fbtrace::output
