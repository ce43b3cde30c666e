// fbsheet's pictures: each image drawn by its kind (colour, depth, normals, motion, labels,
// ...) into a cell, the cells laid out in a grid with a label under each.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "framebuffers/typed_image.h"
#include "tools/image_kind.h"

namespace fbtrace::tools {

/// An 8-bit sRGB-encoded colour.
struct Rgb8 {
    std::uint8_t r = 0, g = 0, b = 0;
    bool operator==(const Rgb8&) const = default;
};

/// Where a depth image has no hit (z = 0, SPEC.md §1).
inline constexpr Rgb8 kNoHitColour = {40, 70, 190};
/// Where a depth is negative, infinite or NaN (no valid depth).
inline constexpr Rgb8 kInvalidColour = {220, 30, 30};
/// Behind everything: the gaps between cells.
inline constexpr Rgb8 kBackground = {24, 24, 24};

/// Pixels of 8-bit RGB, rows from the top.
struct Canvas {
    int width = 0;
    int height = 0;
    std::vector<Rgb8> pixels;

    /// A width × height canvas filled with `fill`.
    Canvas(int w, int h, Rgb8 fill);
    Rgb8& at(int x, int y) { return pixels[index(x, y)]; }
    const Rgb8& at(int x, int y) const { return pixels[index(x, y)]; }
    std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x);
    }
};

/// The colour of a label (0: black): a hash of it, bright enough to tell from black.
Rgb8 label_colour(std::uint32_t label);

/// A few words on what the colours of `visual` mean ("near bright, blue no hit").
std::string_view legend(Visual visual);

/// `image` drawn as `visual` into a width × height picture (nearest pixel, rows from the top:
/// the image's top row first). nullopt with `error` if the image cannot be read as a plane.
std::optional<Canvas> visualise(const fb::TypedImage& image, Visual visual, int width, int height,
                                std::string& error);

/// One cell of a sheet: an image, how to draw it, and two lines of caption.
struct SheetCell {
    const fb::TypedImage* image = nullptr;
    Visual visual = Visual::kColour;
    std::string title;   // the file name (and layer)
    std::string detail;  // the type and what the colours mean
};

/// Sheet geometry: 0 means the default (a near-square grid; the widest image capped at
/// kDefaultCellWidth).
struct SheetOptions {
    int columns = 0;
    int cell_width = 0;
};

/// The default and the limits of the cell width.
inline constexpr int kDefaultCellWidth = 320;
inline constexpr int kMinCellWidth = 32;
inline constexpr int kMaxCellWidth = 4096;
/// Gap between cells and around the sheet, and the caption's height below each picture.
inline constexpr int kMargin = 6;
inline constexpr int kCaptionHeight = 20;

/// The sheet of `cells` in order, row by row. nullopt with `error` if an image cannot be drawn.
std::optional<Canvas> make_sheet(const std::vector<SheetCell>& cells, const SheetOptions& options,
                                 std::string& error);

/// The canvas as an rgb image (rows bottom to top, as TypedImage keeps them).
fb::TypedImage to_image(const Canvas& canvas);

}  // namespace fbtrace::tools
