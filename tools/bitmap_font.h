// A 5 × 7 bitmap font of printable ASCII for the labels of fbsheet's contact sheets.
#pragma once

namespace fbtrace::tools {

/// Glyph size in pixels; text advances by kGlyphWidth + 1 per character.
inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 7;
inline constexpr int kGlyphAdvance = kGlyphWidth + 1;

/// True if pixel (x, y) of the glyph of `c` is set (y = 0 is the top row). Characters outside
/// printable ASCII draw as '?'.
bool glyph_pixel(char c, int x, int y);

}  // namespace fbtrace::tools
