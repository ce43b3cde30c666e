// Cryptomatte ids and the ranking filter (Cryptomatte specification 1.2).
#include "framebuffers/cryptomatte.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "framebuffers/resolve.h"

namespace fbtrace::fb {
namespace {

// Published test vectors of MurmurHash3_x86_32 (key, seed, hash).
TEST(Cryptomatte, MurmurHash3MatchesItsPublishedVectors) {
    struct Vector {
        std::string key;
        std::uint32_t seed, hash;
    };
    const std::vector<Vector> vectors = {
        {"", 0, 0},
        {"", 1, 0x514e28b7u},
        {"", 0xffffffffu, 0x81f16f39u},
        {std::string(4, '\0'), 0, 0x2362f9deu},
        {"aaaa", 0x9747b28cu, 0x5a97808au},
        {"abc", 0, 0xb3dd93fau},
        {"hello", 0, 0x248bfa47u},
        {"Hello, world!", 0x9747b28cu, 0x24884cbau},
        {"The quick brown fox jumps over the lazy dog", 0x9747b28cu, 0x2fa826cdu},
    };
    for (const Vector& v : vectors)
        EXPECT_EQ(murmur3_32(v.key, v.seed), v.hash) << '"' << v.key << "\" seed " << v.seed;
}

// The specification's manifest examples give the float ids' bits of three names.
TEST(Cryptomatte, IdsMatchTheSpecificationsManifestExamples) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(crypto_id("bunny")), 0x13851a76u);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(crypto_id("default")), 0x42c9679fu);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(crypto_id("bunny_porcelain_mat")), 0xb24b26d4u);
    CryptoNames names;
    names.add("default");
    names.add("bunny");
    names.add("bunny");  // a name placed twice is one entry
    EXPECT_EQ(crypto_manifest(names), R"({"bunny":"13851a76","default":"42c9679f"})");
    CryptoNames odd;
    odd.add("a\"b\\c\n");
    EXPECT_EQ(crypto_manifest(odd).substr(0, 16), R"({"a\"b\\c\u000a")");
}

// The exponent is clamped to 1..254: no id is zero, denormal, infinite or NaN; sign and
// mantissa are the hash's.
TEST(Cryptomatte, FloatConversionClampsTheExponent) {
    EXPECT_EQ(std::bit_cast<std::uint32_t>(hash_to_float(0x00000000u)), 0x00800000u);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(hash_to_float(0x807fffffu)), 0x80ffffffu);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(hash_to_float(0x7f800001u)), 0x7f000001u);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(hash_to_float(0xffffffffu)), 0xff7fffffu);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(hash_to_float(0x3f800000u)), 0x3f800000u);
    EXPECT_EQ(crypto_key("CryptoObject").size(), 7u);
    EXPECT_EQ(label_name(16777217u), "tag 16777217");
    EXPECT_NE(crypto_id(label_name(16777216u)), crypto_id(label_name(16777217u)));
}

// Resolves one pixel whose samples carry object ids (0: a miss), with `ranks` pairs.
std::vector<float> rank_pixel(const std::vector<std::uint32_t>& ids,
                              const std::vector<std::string>& names, int ranks) {
    Plan plan;
    plan.request_ranks(BufferId::kCryptoObject, ranks);
    for (const std::string& n : names)
        plan.crypto[0].add(n);
    SampleBlock block;
    block.configure(plan.channels(), plan);
    const std::size_t first = block.append(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) {
        block.x(first + i) = block.y(first + i) = 0.5f;
        block.rgba(first + i)[3] = ids[i] ? 1.0f : 0.0f;
        block.label(BufferId::kCryptoObject, first + i) = ids[i];
    }
    PixelGrid grid;
    grid.reset({0, 0, 1, 1}, false);
    grid.begin[0] = static_cast<std::uint32_t>(first);
    grid.count[0] = static_cast<std::uint32_t>(ids.size());
    FrameBufferSet out(plan, 1, 1);
    ResolveScratch scratch;
    Resolver(plan).resolve(grid, block, {0, 0, 1, 1}, 0, out, scratch);
    const Plane* p = out.find(BufferId::kCryptoObject, Interp::kLast);
    return {p->values.data(), p->values.data() + p->components};
}

TEST(Cryptomatte, RanksAreCoverageSortedWithMissesInTheWeight) {
    // 8 samples: "b" 3, "a" 2, "c" 2, two misses; a and c tie and go by their ids' bits.
    const std::vector<float> r = rank_pixel({2, 1, 2, 0, 3, 2, 1, 3}, {"a", "b", "c"}, 4);
    ASSERT_EQ(r.size(), 8u);
    EXPECT_EQ(r[0], crypto_id("b"));
    EXPECT_EQ(r[1], 3.0f / 8);
    const float a = crypto_id("a"), c = crypto_id("c");
    const bool a_first = std::bit_cast<std::uint32_t>(a) < std::bit_cast<std::uint32_t>(c);
    EXPECT_EQ(r[2], a_first ? a : c);
    EXPECT_EQ(r[4], a_first ? c : a);
    EXPECT_EQ(r[3], 2.0f / 8);
    EXPECT_EQ(r[5], 2.0f / 8);
    EXPECT_EQ(r[6], 0.0f);  // unused rank
    EXPECT_EQ(r[7], 0.0f);
}

TEST(Cryptomatte, NamesThatHashAlikeAreOneIdAndExtraIdsFallOff) {
    // Two instances named "a" are one id: 4 of 6 samples.
    const std::vector<float> r = rank_pixel({1, 2, 1, 2, 3, 4}, {"a", "a", "b", "c"}, 1);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_EQ(r[0], crypto_id("a"));
    EXPECT_EQ(r[1], 4.0f / 6);
}

}  // namespace
}  // namespace fbtrace::fb
