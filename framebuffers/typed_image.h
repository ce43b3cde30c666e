// TypedImage: pixels already converted to one data type, as format writers take them and
// format readers return them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "framebuffers/data_type.h"

namespace fbtrace::fb {

/// Pixels of one data type. Rows are stored bottom to top (y = 0 is the bottom row, as in
/// mental ray's files and output shaders); components interleaved; host byte order.
/// A `bit` image holds one byte (0 or 1) per pixel; formats pack it.
struct TypedImage {
    DataTypeId type = DataTypeId::kRgba;
    int width = 0;
    int height = 0;
    /// Components of a type whose table row says 0 (Cryptomatte: 2 x ranks); else unused.
    int own_components = 0;
    std::vector<std::uint8_t> bytes;

    int components() const {
        const int table = data_type(type).components;
        return table > 0 ? table : own_components;
    }
    ComponentType component() const { return data_type(type).component; }
    std::size_t values() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height) *
               static_cast<std::size_t>(components());
    }

    /// Sizes `bytes` for width × height pixels of `t`, zero-filled.
    /// `components` is used only by types whose table row has none (Cryptomatte).
    void allocate(DataTypeId t, int w, int h, int components = 0) {
        type = t;
        own_components = data_type(t).components > 0 ? 0 : components;
        width = w;
        height = h;
        bytes.assign(values() * static_cast<std::size_t>(component_bytes(component())), 0);
    }

    /// Component `c` of pixel (x, y) as an unsigned integer (kU8, kU16, kU32, kBit, kHalf bits).
    std::uint32_t uint_at(int x, int y, int c) const;
    /// Component `c` of pixel (x, y) as float (kFloat; kHalf decoded; integers unscaled).
    float float_at(int x, int y, int c) const;
    void set_uint(int x, int y, int c, std::uint32_t v);
    void set_float(int x, int y, int c, float v);

    std::size_t value_index(int x, int y, int c) const {
        return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)) *
                   static_cast<std::size_t>(components()) +
               static_cast<std::size_t>(c);
    }
};

}  // namespace fbtrace::fb
