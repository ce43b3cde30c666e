// Cryptomatte ids (Cryptomatte specification 1.2, "ID Generation"): MurmurHash3_x86_32 of a
// name, its float32 form, the metadata key of a layer and the JSON manifest.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace fbtrace::fb {

/// MurmurHash3_x86_32 of `key` (Austin Appleby's public-domain algorithm, written from its
/// description): 4-byte little-endian blocks, the tail, then the finalisation mix.
std::uint32_t murmur3_32(std::string_view key, std::uint32_t seed = 0);

/// The specification's uint32_to_float32: the hash's bits as a float, with the exponent
/// clamped to 1..254 so that no id is a zero, a denormal, an infinity or a NaN.
float hash_to_float(std::uint32_t hash);

/// hash_to_float(murmur3_32(name)).
float crypto_id(std::string_view name);

/// The name a label has in the crypto_label layer: "tag 5".
std::string label_name(std::uint32_t label);

/// The names of one layer, each with its id; a sample's id column holds index + 1 (0: none).
struct CryptoNames {
    std::vector<std::string> names;
    std::vector<float> ids;

    /// Appends `name`; returns the id a sample column holds for it (index + 1).
    std::uint32_t add(std::string name);
};

/// The metadata key of a layer: the first 7 hex digits of its name's hash.
std::string crypto_key(std::string_view layer_name);

/// The manifest: {"name":"<8 hex digits of the id's bits>",...}, names sorted, each once,
/// JSON-escaped.
std::string crypto_manifest(const CryptoNames& names);

}  // namespace fbtrace::fb
