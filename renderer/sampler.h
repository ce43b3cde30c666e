// Sampler: where and when a frame is sampled (SPEC.md §4) — levels from `samples min max`
// (negative: one sample per 2^|level| × 2^|level| pixels on a lattice), jittered positions,
// samplelock, shutter times, and the contrast test that decides where to refine. Every value
// is a deterministic function of (pixel, level, index, frame), so any tile, thread or machine
// that revisits a sample gets the same position, time and refinement decision.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "framebuffers/resolve.h"
#include "framebuffers/sample_block.h"

namespace fbtrace::render {

/// What fixes the sample pattern of one frame.
struct PatternParams {
    float jitter = 0.0f;        // 0: cell centres; f: up to f/2 of the cell width
    float shutter_open = 0.0f;  // sample times in [open, close]
    float shutter_close = 0.0f;
    std::uint32_t frame_seed = 0;  // 0 with samplelock on; the frame number otherwise
};

/// The options that fix a frame's pattern, as the scene states them.
struct PatternOptions {
    float jitter = 0.0f;
    bool motion = false;
    float shutter_delay = 0.0f;
    float shutter_close = 0.0f;
    bool samplelock = true;
    int frame = 0;
};

/// The pattern of one frame: motion blur over [delay, close] when motion is on and close >
/// delay (otherwise every sample at the delay, or at 0 without motion); samplelock on gives
/// every frame the same positions.
PatternParams pattern_for(const PatternOptions& options);

/// The sampler of one frame (SPEC.md §4).
struct SamplerSettings {
    int min_level = -2;
    int max_level = 0;
    std::array<float, 4> contrast = {0.1f, 0.1f, 0.1f, 0.1f};
    bool refine_on_labels = false;  // labels planned: refine where they differ
    PatternParams pattern;
    fb::PixelRect window;  // the sampled part of the image
    int tile_size = 32;
};

/// A sample's raster position and time.
struct SamplePosition {
    float x, y, time;
};

/// One camera sample to trace: where, when, and the block slot its record goes to.
struct SampleRequest {
    float x, y, time;
    std::uint32_t slot;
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

/// Samples a pixel holds at level `level` ≥ 0: a 2^level × 2^level grid.
inline int samples_at_level(int level) {
    return 1 << (2 * level);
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

/// The lattice of one axis at a coarse level: every `spacing`-th pixel of [lo, hi), and
/// always the last one (hi - 1).
std::vector<int> lattice_coordinates(int lo, int hi, int spacing);

/// The contrast test over a range of samples: whether any of R, G, B, A spans more than the
/// contrast, or (with labels) two labels differ.
class ContrastRange {
  public:
    /// Widens the range by one sample's colour and label (read only `with_labels`).
    void add(const float* rgba, std::uint32_t label, bool with_labels) {
        for (int c = 0; c < 4; ++c) {
            lowest_[c] = std::min(lowest_[c], rgba[c]);
            highest_[c] = std::max(highest_[c], rgba[c]);
        }
        if (!with_labels) return;
        if (have_label_ && label != label_) labels_differ_ = true;
        label_ = label;
        have_label_ = true;
    }
    /// Whether the samples added so far need more samples at `contrast`.
    bool exceeds(const std::array<float, 4>& contrast) const {
        for (int c = 0; c < 4; ++c)
            if (highest_[c] - lowest_[c] > contrast[c]) return true;
        return labels_differ_;
    }

  private:
    std::array<float, 4> lowest_{kInf, kInf, kInf, kInf};
    std::array<float, 4> highest_{-kInf, -kInf, -kInf, -kInf};
    static constexpr float kInf = std::numeric_limits<float>::infinity();
    std::uint32_t label_ = 0;
    bool have_label_ = false;
    bool labels_differ_ = false;
};

/// Where the sampler sends its batches: traces `requests[0, count)` and fills every
/// configured column of their slots in `block` before returning.
class BatchTracer {
  public:
    /// Traces one batch of requests into their slots.
    virtual void trace(const SampleRequest* requests, std::size_t count,
                       fb::SampleBlock& block) = 0;

  protected:
    ~BatchTracer() = default;
};

/// Per-thread state of the sampler, reused from tile to tile (keeps its capacity).
struct SamplerScratch {
    std::vector<SampleRequest> requests;  // the batch being gathered
    fb::PixelRect area;                   // where pixel state is kept
    std::vector<std::int8_t> level;       // final level per pixel
    std::vector<std::int32_t> sets;       // first slot of the set at level k (k >= 0), or -1
    int levels = 1;                       // set slots per pixel
    std::vector<fb::LatticeCell> cells, next_cells;  // coarse cells of this and the next level
    std::vector<std::pair<int, int>> column_spans, row_spans;  // lattice intervals of a cell
    std::vector<std::pair<int, int>> candidates, refined;      // pixels at a fine level
};

/// The sampler of one frame: chooses each tile's samples level by level, hands them to a
/// tracer in batches, and tells the resolve which samples each pixel holds.
class Sampler {
  public:
    /// `filter_halo`: pixels beyond a tile that the resolve's filter reads.
    Sampler(const SamplerSettings& settings, int filter_halo);

    /// Samples `tile` and the pixels around it that its resolve reads: clears `block`,
    /// appends every sample to it, has `tracer` fill them batch by batch, and leaves in
    /// `grid` (covering tile ⊕ (pad + halo), clipped to the window) each pixel's final samples
    /// and, for unsampled pixels, the lattice cell they bridge from.
    void sample_tile(const fb::PixelRect& tile, SamplerScratch& scratch, fb::SampleBlock& block,
                     BatchTracer& tracer, fb::PixelGrid& grid) const;

    /// How far an unsampled pixel may be from the sampled pixels it copies or bridges from.
    int pad() const { return pad_; }
    /// Pixels beyond a tile that the resolve's filter reads (sampled too).
    int filter_halo() const { return filter_halo_; }
    /// The settings, with max level ≥ min level and jitter in [0, 1].
    const SamplerSettings& settings() const { return settings_; }
    /// Lattice coordinates of coarse level `level` < 0 across the window.
    const std::vector<int>& lattice_columns(int level) const;
    /// Lattice coordinates of coarse level `level` < 0 down the window.
    const std::vector<int>& lattice_rows(int level) const;

  private:
    SamplerSettings settings_;
    int filter_halo_ = 0;
    int pad_ = 0;
    // Lattice coordinates of coarse level min + i (spacing 2^|level|, the last row and column
    // always sampled).
    std::vector<std::vector<int>> columns_, rows_;
};

}  // namespace fbtrace::render
