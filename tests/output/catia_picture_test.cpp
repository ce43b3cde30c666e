// CATIA PICTURE (`picture`): no published layout, so the format refuses with the reason and has
// no reader (docs/formats-legacy.md lists where we looked).
#include "output/formats/catia_picture.h"

#include <gtest/gtest.h>

#include "tests/output/oracle.h"

namespace fbtrace::output {
namespace {

TEST(CatiaPicture, RefusesWithTheReasonAndHasNoReader) {
    const FormatDesc* f = find_format("picture");
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(default_type(*f), fb::DataTypeId::kRgb);  // the seed's table
    ByteSink sink;
    EXPECT_FALSE(f->write(test::sample_image(fb::DataTypeId::kRgb, 4, 4), {}, sink));
    EXPECT_EQ(sink.error(),
              "format \"picture\" (CATIA PICTURE) cannot be written: no description of its layout "
              "was found, and a guessed one could be misread by CATIA (see "
              "docs/formats-legacy.md); write \"rgb\" (SGI) or \"iff\" (Maya) instead");
    EXPECT_EQ(sink.bytes().size(), 0u);
    EXPECT_EQ(f->read, nullptr);
    EXPECT_EQ(detect_format(std::vector<std::uint8_t>{1, 2, 3}, "x.picture"), nullptr);
}

}  // namespace
}  // namespace fbtrace::output
