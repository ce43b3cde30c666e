// Sample positions and times: a deterministic function of (pixel, level, index, frame), so
// any tile, thread or machine that revisits a sample gets the same values (SPEC.md §4).
#pragma once

#include <cstdint>

namespace fbtrace::render {

/// What fixes the pattern of one frame.
struct PatternParams {
    float jitter = 0.0f;        // 0: cell centres; f: up to f/2 of the cell width
    float shutter_open = 0.0f;  // sample times in [open, close]
    float shutter_close = 0.0f;
    std::uint32_t frame_seed = 0;  // 0 with samplelock on; the frame number otherwise
};

/// A sample's raster position and time.
struct SamplePosition {
    float x, y, time;
};

/// 64-bit integer hash (a multiply-xorshift finaliser) of a key.
inline std::uint64_t mix64(std::uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ULL;
    k ^= k >> 33;
    return k;
}

/// Sample `index` of pixel (px, py) at level `level` ≥ 0: cell (index mod 2^level,
/// index div 2^level) of the pixel's 2^level × 2^level grid. Coarse-lattice samples are
/// level 0, index 0 (the pixel centre).
inline SamplePosition sample_position(int px, int py, int level, int index,
                                      const PatternParams& p) {
    const int n = 1 << level;
    const int a = index & (n - 1);
    const int b = index >> level;
    const float cell = 1.0f / static_cast<float>(n);
    float jx = 0.0f, jy = 0.0f, jt = 0.5f;
    const bool blur = p.shutter_close > p.shutter_open;
    if (p.jitter > 0.0f || blur) {
        // One hash of the spread-out key gives three 21-bit uniforms: x, y and time.
        const std::uint64_t key =
            static_cast<std::uint64_t>(static_cast<std::uint32_t>(px)) * 0x9e3779b97f4a7c15ULL ^
            static_cast<std::uint64_t>(static_cast<std::uint32_t>(py)) * 0xc2b2ae3d27d4eb4fULL ^
            (static_cast<std::uint64_t>(static_cast<std::uint32_t>(index)) |
             static_cast<std::uint64_t>(level) << 24 |
             static_cast<std::uint64_t>(p.frame_seed) << 32) *
                0x165667b19e3779f9ULL;
        const std::uint64_t h = mix64(key);
        constexpr float k21 = 1.0f / 2097152.0f;
        jx = (static_cast<float>(h & 0x1fffff) * k21 - 0.5f) * p.jitter;
        jy = (static_cast<float>((h >> 21) & 0x1fffff) * k21 - 0.5f) * p.jitter;
        jt = static_cast<float>((h >> 42) & 0x1fffff) * k21;
    }
    SamplePosition s;
    s.x = static_cast<float>(px) + (static_cast<float>(a) + 0.5f + jx) * cell;
    s.y = static_cast<float>(py) + (static_cast<float>(b) + 0.5f + jy) * cell;
    s.time = blur ? p.shutter_open + (p.shutter_close - p.shutter_open) * jt : p.shutter_open;
    return s;
}

}  // namespace fbtrace::render
