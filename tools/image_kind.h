// How the companion tools present each kind of data (fbinfo's channels and statistics,
// fbsheet's pictures): one table row per data-type semantic.
#pragma once

#include <string_view>
#include <vector>

#include "framebuffers/data_type.h"
#include "output/formats/format.h"

namespace fbtrace::tools {

/// How fbsheet draws an image.
enum class Visual : unsigned char {
    kColour,        // clamped to 0..1, sRGB-encoded, over a checkerboard where alpha < 1
    kGrey,          // a fraction (alpha, coverage): the value as grey, no curve
    kDepth,         // grey ramp between the nearest and farthest hit, near bright; no hit marked
    kNormal,        // X Y Z * 0.5 + 0.5 as R G B; null vector (no hit) black
    kMotion,        // colour wheel: hue = direction in X, Y; saturation = length / longest
    kLabel,         // a distinct colour per label, 0 (no hit) black
    kBit,           // black and white
    kUv,            // U V * 0.5 + 0.5 as R G, B 0.5
    kRange,         // each channel stretched over its finite range (positions, times, counts)
    kRaster,        // 2D colour wheel of the first two channels (raster motion): hue = direction,
                    // value = length / longest; none black
    kCryptomatte,   // every rank's id colour (as labels are coloured) times its coverage, summed:
                    // flat colours inside objects, blends where they share a pixel
    kRankCoverage,  // Cryptomatte: rank 0's coverage as grey (fbsheet's second picture of one)
    kDeep,          // deep samples flattened front to back, drawn as kColour
};

/// One row of the table.
struct KindDesc {
    fb::Semantic semantic;
    std::string_view kind;    // "colour", "depth", "label", ...
    std::string_view stored;  // components as stored, space-separated: "R G B E"
    std::string_view values;  // channels of the value plane (fb::to_plane): "R G B"
    Visual visual;
};

/// The row of a data type.
const KindDesc& kind_of(fb::DataTypeId type);

/// How to draw one image of a file: by the content a layer names (user buffers of an EXR
/// file: "P", "uv", "Ng", "time", "samples"), else by its type.
Visual visual_of(const output::ImageLayer& layer);

/// The space-separated names of `names` ("R G B" -> "R", "G", "B").
std::vector<std::string_view> words(std::string_view names);

/// "8-bit unsigned", "16-bit half float", ...: how one component is stored.
std::string_view component_words(fb::ComponentType c);

}  // namespace fbtrace::tools
