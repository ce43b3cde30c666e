// The fast run-length paths against simple references: plan_rle_values() against plan_rle() on
// edge-case and random rows, and every run-length writer's bytes on edge-case images against
// those main's writers (before issue 13's fast paths) wrote, as sizes and FNV-1a hashes.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "output/formats/format.h"
#include "output/formats/rle.h"
#include "tests/output/rle_rows.h"

namespace fbtrace::output {
namespace {

/// The limits the writers plan with: (max run, max literal).
const std::pair<std::size_t, std::size_t> kLimits[] = {{128, 128}, {127, 127}, {65535, 128},
                                                       {255, 255}, {2, 2},     {3, 128}};

template <typename T>
void expect_same_plan(const std::vector<T>& v, const std::string& what) {
    for (const auto& [max_run, max_literal] : kLimits) {
        std::vector<RlePacket> fast, reference;
        plan_rle_values(v.data(), v.size(), max_run, max_literal, fast);
        plan_rle(
            v.size(), max_run, max_literal,
            [&](std::size_t i, std::size_t j) { return v[i] == v[j]; }, reference);
        ASSERT_EQ(fast.size(), reference.size()) << what << " limits " << max_run;
        for (std::size_t k = 0; k < fast.size(); ++k) {
            EXPECT_EQ(fast[k].run, reference[k].run) << what << " packet " << k;
            EXPECT_EQ(fast[k].start, reference[k].start) << what << " packet " << k;
            EXPECT_EQ(fast[k].length, reference[k].length) << what << " packet " << k;
        }
    }
}

/// Rows of every edge-case pattern at lengths around the limits, and random rows over
/// alphabets of 2, 3 and 256 values, as `T`.
template <typename T>
void check_type() {
    std::mt19937 rng(13);
    for (int length : {0,   1,   2,   3,   7,   8,   9,   15,  16,   17,  63,
                       64,  65,  127, 128, 129, 130, 255, 256, 257, 1000, 4096}) {
        for (int p = 0; p < test::kRlePatterns; ++p) {
            std::vector<T> v(static_cast<std::size_t>(length));
            for (int x = 0; x < length; ++x)
                v[static_cast<std::size_t>(x)] = static_cast<T>(test::rle_pattern(p, x));
            expect_same_plan(v,
                             "pattern " + std::to_string(p) + " length " + std::to_string(length));
        }
        for (unsigned alphabet : {2u, 3u, 256u}) {
            std::vector<T> v(static_cast<std::size_t>(length));
            for (T& e : v)
                e = static_cast<T>(rng() % alphabet);
            expect_same_plan(
                v, "random " + std::to_string(alphabet) + " length " + std::to_string(length));
        }
    }
    // A long run that crosses the 8-byte steps and the 64-bit words of equal pairs at every
    // offset.
    for (std::size_t offset = 0; offset < 66; ++offset) {
        std::vector<T> v(300, 5);
        for (std::size_t i = 0; i < offset; ++i)
            v[i] = static_cast<T>(i);
        v[offset + 200] = 9;
        expect_same_plan(v, "run at offset " + std::to_string(offset));
    }
}

TEST(RlePlan, FastPlanMatchesTheReferenceForBytes) {
    check_type<std::uint8_t>();
}

TEST(RlePlan, FastPlanMatchesTheReferenceForWiderValues) {
    check_type<std::uint16_t>();
    check_type<std::uint32_t>();
    check_type<std::uint64_t>();
}

struct Expected {
    const char* name;
    std::size_t size;
    std::uint64_t hash;
};

// Printed by main's writers (commit f744386, before the fast paths) for test::rle_cases().
const Expected kExpected[] = {
    {"rla-rgba-1100", 114974, 0x9e33af2dbe8b7f0fu},
    {"rla-rgba_16-1100", 228728, 0x49c671491c97d7f3u},
    {"rla-rgba_fp-1100", 705220, 0x58ab24c097c9a1cdu},
    {"rla-rgb-1100", 85812, 0x20fc9165a3165410u},
    {"rla-rgb_16-1100", 170484, 0x9cc44f65a140ea83u},
    {"rla-rgb_fp-1100", 529140, 0xefb523b214e561b0u},
    {"rla-rgbe-1100", 114974, 0x9e33af2dbe8b7f0fu},
    {"rlb-rgba-1100", 114974, 0x25a2fd575395bc5eu},
    {"pic-rgba-1100", 153232, 0x4a39b7ce51bea19au},
    {"pic-rgba_16-1100", 298423, 0x6dd00deabcd184f3u},
    {"pic-rgb-1100", 124198, 0x92f26ec0be6b8667u},
    {"pic-rgb_16-1100", 244441, 0xf0414d35864a08e2u},
    {"pic-rgba-35000", 333589, 0x8473f1f3f359e37cu},
    {"Zpic-z-300", 24000, 0x78914a43c62ec180u},
    {"alias-rgb-1100", 160334, 0xdf2d90ca4b445d3eu},
    {"rgb-rgba-1100", 116056, 0xb072ff52f8194267u},
    {"rgb-rgba_16-1100", 230320, 0x3a4e48548021b994u},
    {"rgb-rgb-1100", 86534, 0xc6856883041a0e6fu},
    {"rgb-rgb_16-1100", 171596, 0x6b1487414a07594fu},
    {"iff-rgba-200", 55864, 0x7ac270ffc289fb44u},
    {"iff-rgb-200", 41848, 0x425988e5172e55e0u},
    {"iff-rgba_16-200", 111456, 0x4e5a6f9f01149967u},
    {"bmp-rgb-1100", 45674, 0xce1ef6a1a610de71u},
    {"qntpal-rgb-720", 829440, 0xa57f0789ce94b123u},
    {"qntntsc-rgb-720", 699840, 0x2f844a26965f2f16u},
};

std::uint64_t fnv1a(const std::vector<std::uint8_t>& bytes) {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint8_t b : bytes) {
        h ^= b;
        h *= 1099511628211ull;
    }
    return h;
}

/// Every case written with `threads` worker threads (0: tbb's default) matches main's bytes.
void expect_main_bytes(int threads) {
    std::unique_ptr<tbb::global_control> limit;
    if (threads > 0)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<std::size_t>(threads));
    const std::vector<test::RleCase> cases = test::rle_cases();
    ASSERT_EQ(cases.size(), std::size(kExpected));
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const test::RleCase& c = cases[i];
        fb::TypedImage im = test::rle_edge_image(c.type, c.width, c.height);
        if (c.few) im = test::few_colours(im);
        const FormatDesc* f = find_format(c.keyword);
        ASSERT_NE(f, nullptr) << c.keyword;
        ByteSink sink;
        ASSERT_TRUE(f->write(im, {}, sink)) << sink.error();
        const std::string name = std::string(c.keyword) + "-" +
                                 std::string(fb::data_type(c.type).name) + "-" +
                                 std::to_string(c.width);
        EXPECT_EQ(name, kExpected[i].name);
        EXPECT_EQ(sink.bytes().size(), kExpected[i].size) << name;
        EXPECT_EQ(fnv1a(sink.bytes()), kExpected[i].hash) << name;
    }
}

TEST(RleWriters, EdgeCaseImagesKeepMainsBytes) {
    expect_main_bytes(0);
}

TEST(RleWriters, OneThreadWritesTheSameBytes) {
    expect_main_bytes(1);
}

}  // namespace
}  // namespace fbtrace::output
