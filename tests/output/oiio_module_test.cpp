// The registry's OpenImageIO paths through libfbtrace_oiio.so: the rows say which formats need
// it, their signatures work without it, and the first use from several threads at once loads
// it once and every write succeeds (the output stage runs writers in parallel).
#include "output/formats/oiio_module.h"

#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "tests/support/test_support.h"

namespace fbtrace::output {
namespace {

bool self_maps(const std::string& name) {
    return test::read_text("/proc/self/maps").find(name) != std::string::npos;
}

TEST(OiioModule, RowsSayWhatNeedsOpenImageIo) {
    for (const FormatDesc& f : formats()) {
        SCOPED_TRACE(std::string(f.keyword));
        // OpenImageIO's bytes and OpenImageIO's reader: exactly the rows that load the module.
        EXPECT_EQ(oiio_use(f) == OiioUse::kAll, f.library_bytes);
        EXPECT_EQ(oiio_use(f) != OiioUse::kNone, f.library_reads);
    }
    EXPECT_EQ(oiio_use(*find_format("exr")), OiioUse::kAll);
    EXPECT_EQ(oiio_use(*find_format("png")), OiioUse::kAll);
    EXPECT_EQ(oiio_use(*find_format("tga")), OiioUse::kReads);
    EXPECT_EQ(oiio_use(*find_format("ct")), OiioUse::kNone);
}

TEST(OiioModule, SignaturesNeedNoModule) {
    const std::vector<std::uint8_t> exr = {0x76, 0x2f, 0x31, 0x01, 2, 0, 0, 0};
    const std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    EXPECT_EQ(detect_format(exr, "x.bin"), find_format("exr"));
    EXPECT_EQ(detect_format(png, "x.bin"), find_format("png"));
}

TEST(OiioModule, FirstUseFromSeveralThreadsLoadsItOnce) {
    const fb::TypedImage image = test::sample_image(fb::DataTypeId::kRgba, 17, 9);
    const std::vector<std::string_view> keywords = {"png", "exr", "tif", "png", "exr", "jpg"};
    std::vector<ByteSink> sinks(keywords.size());
    std::vector<int> written(keywords.size(), 0);
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < keywords.size(); ++i)
        threads.emplace_back([&, i] {
            const FormatDesc& f = *find_format(keywords[i]);
            const fb::TypedImage* im = &image;
            fb::TypedImage rgb;
            if (!accepts(f, image.type)) {
                rgb = test::sample_image(fb::DataTypeId::kRgb, 17, 9);
                im = &rgb;
            }
            written[i] = f.write(*im, WriteOptions{}, sinks[i]) && sinks[i].ok();
        });
    for (std::thread& t : threads)
        t.join();
    for (std::size_t i = 0; i < keywords.size(); ++i) {
        EXPECT_TRUE(written[i]) << keywords[i] << ": " << sinks[i].error();
        EXPECT_FALSE(sinks[i].bytes().empty()) << keywords[i];
    }
    std::string error;
    const OiioModule* m = oiio_module("exr", error);
    ASSERT_NE(m, nullptr) << error;
    EXPECT_EQ(oiio_module("png", error), m);
    EXPECT_TRUE(self_maps(kOiioModuleFile));
    EXPECT_TRUE(self_maps("libOpenImageIO"));
}

}  // namespace
}  // namespace fbtrace::output
