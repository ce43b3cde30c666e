// TypedImage: pixels already converted to one data type.
#include "framebuffers/typed_image.h"

#include "framebuffers/half.h"

namespace fbtrace::fb {

std::uint32_t TypedImage::uint_at(int x, int y, int c) const {
    const std::size_t i = value_index(x, y, c);
    switch (component()) {
        case ComponentType::kU8:
        case ComponentType::kBit:
            return bytes[i];
        case ComponentType::kU16:
        case ComponentType::kHalf: {
            std::uint16_t v;
            std::memcpy(&v, bytes.data() + i * 2, 2);
            return v;
        }
        case ComponentType::kU32:
        case ComponentType::kFloat: {
            std::uint32_t v;
            std::memcpy(&v, bytes.data() + i * 4, 4);
            return v;
        }
    }
    return 0;
}

float TypedImage::float_at(int x, int y, int c) const {
    switch (component()) {
        case ComponentType::kFloat: {
            float v;
            std::memcpy(&v, bytes.data() + value_index(x, y, c) * 4, 4);
            return v;
        }
        case ComponentType::kHalf:
            return half_to_float(static_cast<std::uint16_t>(uint_at(x, y, c)));
        default:
            return static_cast<float>(uint_at(x, y, c));
    }
}

void TypedImage::set_uint(int x, int y, int c, std::uint32_t v) {
    const std::size_t i = value_index(x, y, c);
    switch (component()) {
        case ComponentType::kU8:
        case ComponentType::kBit:
            bytes[i] = static_cast<std::uint8_t>(v);
            break;
        case ComponentType::kU16:
        case ComponentType::kHalf: {
            const auto s = static_cast<std::uint16_t>(v);
            std::memcpy(bytes.data() + i * 2, &s, 2);
            break;
        }
        case ComponentType::kU32:
        case ComponentType::kFloat:
            std::memcpy(bytes.data() + i * 4, &v, 4);
            break;
    }
}

void TypedImage::set_float(int x, int y, int c, float v) {
    switch (component()) {
        case ComponentType::kFloat:
            std::memcpy(bytes.data() + value_index(x, y, c) * 4, &v, 4);
            break;
        case ComponentType::kHalf:
            set_uint(x, y, c, float_to_half(v));
            break;
        default:
            set_uint(x, y, c, static_cast<std::uint32_t>(v));
            break;
    }
}

}  // namespace fbtrace::fb
