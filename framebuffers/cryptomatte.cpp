// Cryptomatte ids (Cryptomatte specification 1.2).
#include "framebuffers/cryptomatte.h"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <map>

#include "framebuffers/base/json.h"

namespace fbtrace::fb {
namespace {

constexpr std::uint32_t rotl(std::uint32_t x, int r) {
    return (x << r) | (x >> (32 - r));
}

std::string hex8(std::uint32_t v) {
    char text[9];
    std::snprintf(text, sizeof text, "%08x", v);
    return text;
}

}  // namespace

std::uint32_t murmur3_32(std::string_view key, std::uint32_t seed) {
    constexpr std::uint32_t c1 = 0xcc9e2d51u, c2 = 0x1b873593u;
    const auto* data = reinterpret_cast<const unsigned char*>(key.data());
    const std::size_t n = key.size();
    const std::size_t blocks = n / 4;
    std::uint32_t h = seed;
    for (std::size_t i = 0; i < blocks; ++i) {
        std::uint32_t k = static_cast<std::uint32_t>(data[4 * i]) |
                          static_cast<std::uint32_t>(data[4 * i + 1]) << 8 |
                          static_cast<std::uint32_t>(data[4 * i + 2]) << 16 |
                          static_cast<std::uint32_t>(data[4 * i + 3]) << 24;
        k *= c1;
        k = rotl(k, 15);
        k *= c2;
        h ^= k;
        h = rotl(h, 13);
        h = h * 5 + 0xe6546b64u;
    }
    const unsigned char* tail = data + 4 * blocks;
    std::uint32_t k = 0;
    switch (n & 3) {
        case 3:
            k ^= static_cast<std::uint32_t>(tail[2]) << 16;
            [[fallthrough]];
        case 2:
            k ^= static_cast<std::uint32_t>(tail[1]) << 8;
            [[fallthrough]];
        case 1:
            k ^= tail[0];
            k *= c1;
            k = rotl(k, 15);
            k *= c2;
            h ^= k;
            break;
        default:
            break;
    }
    h ^= static_cast<std::uint32_t>(n);
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

float hash_to_float(std::uint32_t hash) {
    const std::uint32_t exponent = std::clamp<std::uint32_t>((hash >> 23) & 0xffu, 1u, 254u);
    const std::uint32_t bits = (hash & 0x807fffffu) | exponent << 23;
    return std::bit_cast<float>(bits);
}

float crypto_id(std::string_view name) {
    return hash_to_float(murmur3_32(name));
}

std::string label_name(std::uint32_t label) {
    return "tag " + std::to_string(label);
}

std::uint32_t CryptoNames::add(std::string name) {
    ids.push_back(crypto_id(name));
    names.push_back(std::move(name));
    return static_cast<std::uint32_t>(names.size());
}

std::string crypto_key(std::string_view layer_name) {
    return hex8(murmur3_32(layer_name)).substr(0, 7);
}

std::string crypto_manifest(const CryptoNames& names) {
    std::map<std::string_view, float> sorted;
    for (std::size_t i = 0; i < names.names.size() && i < names.ids.size(); ++i)
        sorted.emplace(names.names[i], names.ids[i]);
    std::string out = "{";
    for (const auto& [name, id] : sorted) {
        if (out.size() > 1) out += ',';
        append_json_string(out, name);
        out += ':';
        append_json_string(out, hex8(std::bit_cast<std::uint32_t>(id)));
    }
    out += '}';
    return out;
}

}  // namespace fbtrace::fb
