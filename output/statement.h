// Output statements of the camera block (SPEC.md §3): as parsed, and their type lists.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "framebuffers/base/diagnostics.h"
#include "framebuffers/data_type.h"
#include "framebuffers/plan.h"
#include "output/param.h"

namespace fbtrace::output {

/// Field rendering of a file statement (`even` / `odd`, a framebuffer block's `field`).
enum class Field : std::uint8_t {
    kFrame,  // the whole frame
    kEven,   // scan lines 0, 2, 4 ... counted from the top: a file of ceil(height / 2) rows
    kOdd,    // scan lines 1, 3, 5 ... counted from the top: floor(height / 2) rows
};

enum class StatementKind {
    kFile,    // output "type" "fmt" "file"
    kShader,  // output "type" "shader" ( params ) or output "type" = "named_shader"
    kClear,   // bare `output`: clears the list so far
};

/// An output statement as the scene file wrote it. The type list stays text until
/// parse_type_list() resolves it against the user-buffer declarations.
struct OutputStatement {
    StatementKind kind = StatementKind::kFile;
    std::string type_text;  // "+rgba,-z,fb2"; empty = the format's default type
    SourceLoc type_loc;
    std::string format;  // file statements: the format keyword, exactly as written
    std::string file;    // file statements: the file name, relative to --outdir
    std::optional<int> quality;
    std::string compress;
    std::string colorprofile;           // named, not applied (a warning says so)
    Field field = Field::kFrame;        // `even` / `odd`
    bool dod = false;                   // `dod`: the data window (formats that store one)
    std::optional<double> dpi;          // `dpi F`: resolution tag (formats that store one)
    std::optional<bool> premultiplied;  // a framebuffer block's own `premultiplied`
    bool infinite_depth = false;        // `infinite` (fbtrace): no-hit depth as +inf (exr)
    std::optional<int> ranks;           // `ranks N` (fbtrace): Cryptomatte (id, coverage) pairs
    bool rank_data = false;             // `rankdata` (fbtrace): each rank's depth, normal, motion
    std::string shader;                 // shader statements: declaration or named-shader name
    bool named_shader = false;          // `= "name"` form
    std::vector<Param> params;          // shader statements: the parameter list
    std::string framebuffer;            // file statements of framebuffer blocks: their names
    bool nearest_type = false;          // a type the format cannot hold becomes the nearest one
    SourceLoc loc;                      // the `output` keyword (or the framebuffer block)
};

/// One item of a type list such as "+rgba,-z,fb2".
struct TypeItem {
    fb::BufferId buffer = fb::BufferId::kRgba;    // the frame buffer it reads
    fb::DataTypeId type = fb::DataTypeId::kRgba;  // the data type written (fbN: its declared type)
    fb::DataTypeId requested = fb::DataTypeId::kRgba;  // as asked (before nearest_type): sets
                                                       // the buffer's precision
    fb::Interp mode = fb::Interp::kInterpolate;        // explicit sign, else the buffer's default
    bool explicit_mode = false;
    std::string text;
};

/// Parses a comma list of types with optional `+`/`-` per item; `fbN` names user buffer N
/// and takes its type and default mode from `user` (declared in the options block).
/// Errors go to `diags` at `loc`; returns nullopt if any item is bad.
std::optional<std::vector<TypeItem>> parse_type_list(const std::string& text,
                                                     const fb::UserBufferDecls& user,
                                                     const SourceLoc& loc, Diagnostics& diags);

/// The default `+`/`-` mode of a data type's buffer: `+` for colour, alpha and intensity,
/// `-` for z, n, m, tag (seed); user buffers take their declaration's.
fb::Interp default_mode(fb::DataTypeId type);

}  // namespace fbtrace::output
