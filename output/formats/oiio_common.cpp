// What the OpenImageIO-backed format files share (see oiio_common.h).
#include "output/formats/oiio_common.h"

namespace fbtrace::output::oiio {
namespace {

/// Bytes of one row of `image`, as OIIO's (negative) y stride.
OIIO::stride_t row_stride(const fb::TypedImage& image) {
    return static_cast<OIIO::stride_t>(image.width) * image.components() *
           fb::component_bytes(image.component());
}

/// The first byte of the top row (y = height − 1): OIIO starts there and steps down.
std::size_t top_row_offset(const fb::TypedImage& image) {
    return static_cast<std::size_t>(image.height - 1) * static_cast<std::size_t>(row_stride(image));
}

}  // namespace

OIIO::TypeDesc type_of(fb::ComponentType c) {
    switch (c) {
        case fb::ComponentType::kU8:
        case fb::ComponentType::kBit:
            return OIIO::TypeDesc::UINT8;
        case fb::ComponentType::kU16:
            return OIIO::TypeDesc::UINT16;
        case fb::ComponentType::kHalf:
            return OIIO::TypeDesc::HALF;
        case fb::ComponentType::kFloat:
            return OIIO::TypeDesc::FLOAT;
        case fb::ComponentType::kU32:
            return OIIO::TypeDesc::UINT32;
    }
    return OIIO::TypeDesc::UNKNOWN;
}

bool write_rows(OIIO::ImageOutput& out, const fb::TypedImage& image) {
    const auto* top = image.bytes.data() + top_row_offset(image);
    return out.write_image(type_of(image.component()), top, OIIO::AutoStride, -row_stride(image));
}

std::string read_error(const std::string& path, const std::string& what) {
    std::string e = path;
    e += ": offset 0: ";
    e += what;
    return e;
}

std::unique_ptr<OIIO::ImageInput> open_memory(const char* plugin,
                                              std::span<const std::uint8_t> bytes,
                                              const std::string& path,
                                              std::unique_ptr<OIIO::Filesystem::IOMemReader>& proxy,
                                              std::string& error) {
    try {
        proxy = std::make_unique<OIIO::Filesystem::IOMemReader>(bytes.data(), bytes.size());
        OIIO::ImageSpec config;
        // Values as the file stores them: OIIO would otherwise premultiply straight alpha.
        config.attribute("oiio:UnassociatedAlpha", 1);
        void* ptr = proxy.get();
        config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &ptr);
        std::unique_ptr<OIIO::ImageInput> in =
            OIIO::ImageInput::create(plugin, false, &config, proxy.get());
        if (!in) {
            error = read_error(path, OIIO::geterror());
            return nullptr;
        }
        OIIO::ImageSpec spec;
        if (!in->open(path, spec, config)) {
            error = read_error(path, in->geterror());
            return nullptr;
        }
        return in;
    } catch (const std::exception& e) {
        error = read_error(path, e.what());
        return nullptr;
    }
}

std::optional<OIIO::ImageSpec> read_spec(const char* plugin, std::span<const std::uint8_t> bytes) {
    std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
    std::string error;
    const std::unique_ptr<OIIO::ImageInput> in = open_memory(plugin, bytes, "memory", proxy, error);
    if (!in) return std::nullopt;
    return in->spec();
}

bool read_rows(OIIO::ImageInput& in, int begin, int end, OIIO::TypeDesc format, int width,
               int height, std::uint8_t* data) {
    const OIIO::stride_t row = static_cast<OIIO::stride_t>(width) * (end - begin) *
                               static_cast<OIIO::stride_t>(format.size());
    try {
        return in.read_image(0, 0, begin, end, format, data + (height - 1) * row, OIIO::AutoStride,
                             -row);
    } catch (const std::exception&) {
        return false;
    }
}

}  // namespace fbtrace::output::oiio
