// The boundary between the executables and libfbtrace_oiio.so, the module that holds every
// OpenImageIO call: the table its one entry point returns, the loader that finds it, and the
// module-side functions the table points to. No OpenImageIO include: both sides compile it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "output/formats/format.h"
#include "output/formats/oiio_formats.h"

namespace fbtrace::output {

/// Changes whenever OiioModule changes: a module of another layout is refused.
inline constexpr std::uint32_t kOiioModuleVersion = 1;
/// The module's file name.
inline constexpr const char* kOiioModuleFile = "libfbtrace_oiio.so";
/// The module's one exported symbol: extern "C" const OiioModule* fbtrace_oiio_module().
inline constexpr const char* kOiioEntryName = "fbtrace_oiio_module";

/// Writes one image of an OpenImageIO-backed format.
using OiioWriteFn = bool (*)(OiioFormat f, const fb::TypedImage& image, const WriteOptions& options,
                             ByteSink& sink);
/// Reads a whole file of an OpenImageIO-read format ("path: offset 0: why" on failure).
using OiioReadFn = std::optional<fb::TypedImage> (*)(OiioFormat f,
                                                     std::span<const std::uint8_t> bytes,
                                                     const std::string& path, std::string& error);

/// Every OpenImageIO path of the registry, as the module hands them over.
struct OiioModule {
    std::uint32_t version = kOiioModuleVersion;
    std::size_t size = sizeof(OiioModule);  // with the version: the same struct on both sides
    OiioWriteFn write = nullptr;            // jpg, tif, tifu, hdr, ppm, png
    OiioReadFn read = nullptr;              // those and tga, bmp
    LayoutFn tiff_layout = nullptr;
    WriteFn write_exr = nullptr;
    WriteLayersFn write_exr_layers = nullptr;
    ReadFn read_exr = nullptr;
    ReadLayersFn read_exr_layers = nullptr;
    LayoutFn exr_layout = nullptr;
};

/// The type of the module's entry point.
using OiioEntryFn = const OiioModule* (*)();

// In the executables (oiio_loader.cpp).

/// The module, loaded by the first call from whichever thread (std::call_once), never unloaded.
/// nullptr if it cannot be loaded, with `error` = "format "kw" needs OpenImageIO, but
/// libfbtrace_oiio.so cannot be loaded: PATH: why; PATH: why".
const OiioModule* oiio_module(std::string_view keyword, std::string& error);

// In libfbtrace_oiio.so only: the executables reach these through oiio_module().

/// Reads a whole file of format `f`: 8-bit, 16-bit, half or float RGB or RGBA as stored (grey
/// becomes RGB); hdr gives rgbe.
std::optional<fb::TypedImage> read_oiio(OiioFormat f, std::span<const std::uint8_t> bytes,
                                        const std::string& path, std::string& error);
/// TIFF's layout: the Orientation tag (1, 2: rows from the top; 3, 4: from the bottom) and the
/// Compression tag; nullopt for transposed orientations or unreadable headers.
std::optional<FileLayout> tiff_layout(std::span<const std::uint8_t> bytes);
/// Sets `m`'s jpg ... png writer, reader and TIFF layout (oiio_formats.cpp).
void add_oiio_entries(OiioModule& m);

/// Reads every EXR layer we can name; the type comes from our metadata where the file has it,
/// else from the channels (half colour rgba_h, float colour rgba_fp, UINT tag, ...).
std::optional<std::vector<ImageLayer>> read_exr_layers(std::span<const std::uint8_t> bytes,
                                                       const std::string& path, std::string& error);
/// The first EXR layer (the colour if there is one).
std::optional<fb::TypedImage> read_exr(std::span<const std::uint8_t> bytes, const std::string& path,
                                       std::string& error);
/// The EXR header's lineOrder (increasing y: rows from the top) and compression.
std::optional<FileLayout> exr_layout(std::span<const std::uint8_t> bytes);
/// Sets `m`'s exr writers, readers and layout (exr.cpp).
void add_exr_entries(OiioModule& m);

}  // namespace fbtrace::output
