// The samples file of `fbtrace --keep-samples` (docs/samples-file.md): every final sample of
// the frames, with the plan that resolved them, so that the frame-buffer code can resolve
// them again and tools (fbview) can show what each rule combined.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "framebuffers/frame_buffer_set.h"
#include "framebuffers/plan.h"
#include "framebuffers/resolve.h"
#include "framebuffers/sample_block.h"

namespace fbtrace::fb {

/// The file's first 8 bytes, and the version after them.
inline constexpr char kSampleFileMagic[8] = {'F', 'B', 'S', 'A', 'M', 'P', 'L', 'E'};
inline constexpr std::uint32_t kSampleFileVersion = 1;

/// Where the samples file's bytes go, in order. False: they could not be written (the
/// recording stops; the run reports it).
class SampleSink {
  public:
    virtual ~SampleSink() = default;
    virtual bool write(std::span<const std::uint8_t> bytes) = 0;
};

/// A file output statement of the frame, for tools that match files to frames.
struct SampleFileStatement {
    std::string types;   // its type list as resolved, e.g. "-z" or "+rgba,-z"
    std::string format;  // the format keyword
    std::string file;    // the file name as the scene gave it
};

/// What a frame's header says.
struct SampleFrameInfo {
    std::string name;  // the camera instance of the render statement
    int width = 0, height = 0;
    PixelRect window;  // the pixels whose samples the file holds
    int pad = 0;       // how far an unsampled pixel takes its values from (Sampler::pad)
    int min_level = 0, max_level = 0;
    Plan plan;  // the frame's plan: buffers, modes, user buffers, filter, Cryptomatte names
    std::vector<SampleFileStatement> statements;
};

/// One column of the sample records: a buffer's values per sample.
struct SampleColumn {
    BufferId buffer = BufferId::kRgba;
    int components = 0;    // floats, or 1 uint32 when `integer`
    bool integer = false;  // labels and ids
};

/// The columns a frame's records hold, in BufferId order: those of a block configured with
/// the plan's channels.
std::vector<SampleColumn> sample_columns(const Plan& plan);
/// A column's name in the file's documentation and in fbview: the buffer's keyword, with
/// "instance" and "material" for the Cryptomatte object and material id columns.
std::string column_name(BufferId b);

/// The bytes of the file's header (magic and version): once, before the first frame.
std::vector<std::uint8_t> encode_file_header();
/// The chunk that starts a frame.
std::vector<std::uint8_t> encode_frame_header(const SampleFrameInfo& info);
/// Appends the chunk of one tile's pixels `rect` (a tile clipped to the window; nothing when
/// empty): each pixel's count (and lattice cell when it has none), then its samples in the
/// sampler's order. `grid` and `block` are the tile's, the block configured with the frame's
/// plan and channels().kept (its columns are then sample_columns() of that plan). Returns the
/// samples it wrote.
std::uint32_t encode_tile(const PixelGrid& grid, const SampleBlock& block, const PixelRect& rect,
                          std::vector<std::uint8_t>& out);
/// The chunk that ends a frame: how many tiles and samples it held (a check for readers).
std::vector<std::uint8_t> encode_frame_end(std::uint32_t tiles, std::uint64_t samples);

/// A frame read back: the window's pixels in `grid` (its rect is the window), the samples in
/// `block`, and the tiles in the order they were written.
struct SampleFrame {
    SampleFrameInfo info;
    std::vector<SampleColumn> columns;
    PixelGrid grid;
    SampleBlock block;
    std::vector<PixelRect> tiles;
    std::uint64_t samples = 0;
};

/// Reads a samples file. nullopt with `error` ("PATH: offset N: what") if it is not one, is
/// cut short or is inconsistent.
std::optional<std::vector<SampleFrame>> read_sample_file(const std::filesystem::path& path,
                                                         std::string& error);
/// The same from bytes in memory; `name` goes into errors.
std::optional<std::vector<SampleFrame>> parse_sample_file(std::span<const std::uint8_t> bytes,
                                                          const std::string& name,
                                                          std::string& error);

/// Resolves a frame's samples again with `plan` (its own, or another over the same columns),
/// tile by tile as the render did. Pixels of the window are exact where their filter support
/// and padding reach stay inside the window (the whole frame: every pixel).
FrameBufferSet resolve_samples(const SampleFrame& frame, const Plan& plan);

}  // namespace fbtrace::fb
