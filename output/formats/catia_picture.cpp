// CATIA PICTURE (`picture`, Dassault Systèmes): listed by mental ray's format table, but no
// description of its layout exists in public documentation, format encyclopaedias or viewers'
// source (where we looked: docs/formats-legacy.md). Writing refuses with that reason rather
// than guess a layout that CATIA would misread; there is no reader.
#include "output/formats/catia_picture.h"

namespace fbtrace::output {

namespace {

constexpr const char* kRefusal =
    "format \"picture\" (CATIA PICTURE) cannot be written: no description of its layout was "
    "found, and a guessed one could be misread by CATIA (see docs/formats-legacy.md); write "
    "\"rgb\" (SGI) or \"iff\" (Maya) instead";

}  // namespace

bool write_catia_picture(const fb::TypedImage&, const WriteOptions&, ByteSink& sink) {
    sink.fail(kRefusal);
    return false;
}

bool catia_picture_fits(int, int, fb::DataTypeId, std::string& why) {
    why = kRefusal;
    return false;
}

}  // namespace fbtrace::output
