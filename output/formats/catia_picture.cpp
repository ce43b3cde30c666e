// CATIA PICTURE (`picture`, Dassault Systèmes): listed by mental ray's format table, but no
// description of its layout exists in public documentation, format encyclopaedias or viewers'
// source (where we looked: docs/formats-legacy.md). Writing refuses with that reason rather
// than guess a layout that CATIA would misread; there is no reader.
#include "output/formats/catia_picture.h"

#include <climits>

namespace fbtrace::output {

namespace {

constexpr const char* kRefusal =
    "format \"picture\" (CATIA PICTURE) cannot be written: no description of its layout was "
    "found, and a guessed one could be misread by CATIA (see docs/formats-legacy.md); write "
    "\"rgb\" (SGI) or \"iff\" (Maya) instead";

bool write_catia_picture(const fb::TypedImage&, const WriteOptions&, ByteSink& sink) {
    sink.fail(kRefusal);
    return false;
}

}  // namespace

bool catia_picture_fits(int, int, fb::DataTypeId, std::string& why) {
    why = kRefusal;
    return false;
}

// No published layout: writing refuses with the reason (docs/formats-legacy.md).
const FormatDesc& catia_picture_format() {
    static const FormatDesc kRow = {
        .keyword = "picture",
        .extensions = {},
        .types = {fb::DataTypeId::kRgb},
        .compression = "RLE",
        .line_order = LineOrder::kNone,
        .description = "Dassault Systemes CATIA PICTURE (refused: no published layout)",
        .max_dimension = INT_MAX,
        .encode = write_catia_picture,
        .read = nullptr,
        .sniff = nullptr,
        .fits = catia_picture_fits,
    };
    return kRow;
}

}  // namespace fbtrace::output
