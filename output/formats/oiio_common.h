// What the OpenImageIO-backed format files share: in-memory output and input through OIIO's
// IOProxy, exceptions caught at the boundary, bottom-up rows handed over as top-down ones.
// Included only by the OpenImageIO-backed format files (DESIGN.md: the only OIIO include).
#pragma once

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "framebuffers/typed_image.h"
#include "output/byte_sink.h"

namespace fbtrace::output::oiio {

/// OIIO's name of a component type (kU8 -> UINT8, kHalf -> HALF, ...).
OIIO::TypeDesc type_of(fb::ComponentType c);

/// Opens `plugin` ("tiff", "openexr", ...) on a memory buffer, lets `write` write the pixels,
/// closes and appends the file's bytes to `sink`. `write` returns false after OIIO reported.
/// Any OIIO error or exception becomes `sink.fail("<what>: <OIIO's reason>")`.
template <typename WriteFn>
bool write_memory(const char* plugin, const OIIO::ImageSpec& spec, WriteFn write, ByteSink& sink);

/// Writes every row of `image` (bottom-up) as the top-down scanlines OIIO expects.
bool write_rows(OIIO::ImageOutput& out, const fb::TypedImage& image);

/// An OIIO reader open on `bytes` with `oiio:UnassociatedAlpha` set (values as stored). On
/// failure nullptr and `error` = "path: offset 0: <OIIO's reason>".
std::unique_ptr<OIIO::ImageInput> open_memory(const char* plugin,
                                              std::span<const std::uint8_t> bytes,
                                              const std::string& path,
                                              std::unique_ptr<OIIO::Filesystem::IOMemReader>& proxy,
                                              std::string& error);

/// The header of a file of `plugin` held in `bytes` (its attributes: "compression",
/// "Orientation", "openexr:lineOrder", ...); nullopt if OIIO cannot open it.
std::optional<OIIO::ImageSpec> read_spec(const char* plugin, std::span<const std::uint8_t> bytes);

/// Reads channels [begin, end) of the open image as `format` into `data`: width × height
/// pixels of (end − begin) interleaved values, rows bottom-up as TypedImage keeps them.
bool read_rows(OIIO::ImageInput& in, int begin, int end, OIIO::TypeDesc format, int width,
               int height, std::uint8_t* data);

/// "path: offset 0: what" for readers.
std::string read_error(const std::string& path, const std::string& what);

template <typename WriteFn>
bool write_memory(const char* plugin, const OIIO::ImageSpec& spec, WriteFn write, ByteSink& sink) {
    std::string what = "cannot write ";
    what += plugin;
    std::vector<unsigned char> bytes;
    try {
        OIIO::Filesystem::IOVecOutput proxy(bytes);
        std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(plugin);
        if (!out) {
            sink.fail(what + ": " + OIIO::geterror());
            return false;
        }
        if (!out->set_ioproxy(&proxy) || !out->open("memory", spec) || !write(*out) ||
            !out->close()) {
            sink.fail(what + ": " + out->geterror());
            return false;
        }
    } catch (const std::exception& e) {
        sink.fail(what + ": " + e.what());
        return false;
    }
    sink.put_bytes(bytes.data(), bytes.size());
    return sink.ok();
}

}  // namespace fbtrace::output::oiio
