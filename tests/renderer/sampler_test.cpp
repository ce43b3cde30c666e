// The sampler alone (SPEC.md §4), driven by a synthetic tracer that reads an analytic image:
// positions per level (negative levels too), counts per pixel, refinement decisions, shutter
// times, samplelock and determinism across tile sizes, tile orders and threads.
#include "renderer/sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

namespace fbtrace::render {
namespace {

/// What the synthetic image holds at a raster position.
struct Texel {
    std::array<float, 4> rgba{0.0f, 0.0f, 0.0f, 1.0f};
    std::uint32_t label = 0;
};
using Image = std::function<Texel(float x, float y)>;

Texel flat(float, float) {
    return {};
}

// Black left of raster x = 12, white from there on (alpha 1, labels 1 and 2).
Texel edge_at_12(float x, float) {
    Texel t;
    if (x >= 12.0f) t.rgba = {1.0f, 1.0f, 1.0f, 1.0f};
    t.label = x >= 12.0f ? 2u : 1u;
    return t;
}

// A white disc of radius 7 at (16, 12) on black: edges at every angle, inside pixels.
Texel disc(float x, float y) {
    Texel t;
    const float dx = x - 16.0f, dy = y - 12.0f;
    if (dx * dx + dy * dy < 49.0f) t.rgba = {1.0f, 0.5f, 0.25f, 1.0f};
    return t;
}

// Fills each request's slot from the image and remembers its time (the block has no time
// column).
class ImageTracer final : public BatchTracer {
  public:
    explicit ImageTracer(Image image) : image_(std::move(image)) {}
    void trace(const SampleRequest* requests, std::size_t count, fb::SampleBlock& block) override {
        for (std::size_t i = 0; i < count; ++i) {
            const SampleRequest& request = requests[i];
            const Texel texel = image_(request.x, request.y);
            block.x(request.slot) = request.x;
            block.y(request.slot) = request.y;
            std::copy(texel.rgba.begin(), texel.rgba.end(), block.rgba(request.slot));
            block.tag(request.slot) = texel.label;
            if (times_.size() <= request.slot) times_.resize(request.slot + 1);
            times_[request.slot] = request.time;
        }
        traced_ += count;
        ++batches_;
    }
    float time(std::size_t slot) const { return times_[slot]; }
    std::size_t traced() const { return traced_; }
    std::size_t batches() const { return batches_; }

  private:
    Image image_;
    std::vector<float> times_;
    std::size_t traced_ = 0;
    std::size_t batches_ = 0;
};

bool same(const SamplePosition& a, const SamplePosition& b) {
    return a.x == b.x && a.y == b.y && a.time == b.time;
}

bool same(const std::vector<SamplePosition>& a, const std::vector<SamplePosition>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                      [](const SamplePosition& p, const SamplePosition& q) { return same(p, q); });
}

/// Each pixel's final samples, row by row over the window's bounding image.
struct Frame {
    int width = 0;
    std::vector<std::vector<SamplePosition>> pixels;
    const std::vector<SamplePosition>& at(int x, int y) const {
        return pixels[static_cast<std::size_t>(y) * width + x];
    }
    std::size_t count(int x, int y) const { return at(x, y).size(); }
};

SamplerSettings settings_for(int min_level, int max_level, fb::PixelRect window) {
    SamplerSettings settings;
    settings.min_level = min_level;
    settings.max_level = max_level;
    settings.window = window;
    return settings;
}

fb::SampleBlock configured_block() {
    fb::SampleChannels channels;
    channels.tag = true;
    fb::SampleBlock block;
    block.configure(channels, fb::Plan{});
    return block;
}

std::vector<fb::PixelRect> tiles_of(const fb::PixelRect& window, int tile_size) {
    std::vector<fb::PixelRect> tiles;
    for (int y = window.y0; y < window.y1; y += tile_size)
        for (int x = window.x0; x < window.x1; x += tile_size)
            tiles.push_back(
                {x, y, std::min(x + tile_size, window.x1), std::min(y + tile_size, window.y1)});
    return tiles;
}

// Samples every tile of the window; `threads` workers take every threads-th tile, each with
// its own scratch, block and grid; `reversed` visits the tiles last first.
Frame sample_frame(const SamplerSettings& settings, const Image& image, int tile_size = 8,
                   bool reversed = false, int threads = 1, int filter_halo = 0) {
    const Sampler sampler(settings, filter_halo);
    std::vector<fb::PixelRect> tiles = tiles_of(settings.window, tile_size);
    if (reversed) std::reverse(tiles.begin(), tiles.end());
    Frame frame;
    frame.width = settings.window.x1;
    frame.pixels.resize(static_cast<std::size_t>(settings.window.x1) * settings.window.y1);
    auto worker = [&](int first) {
        SamplerScratch scratch;
        fb::SampleBlock block = configured_block();
        fb::PixelGrid grid;
        ImageTracer tracer(image);
        for (std::size_t t = static_cast<std::size_t>(first); t < tiles.size();
             t += static_cast<std::size_t>(threads)) {
            const fb::PixelRect& tile = tiles[t];
            sampler.sample_tile(tile, scratch, block, tracer, grid);
            for (int y = tile.y0; y < tile.y1; ++y)
                for (int x = tile.x0; x < tile.x1; ++x) {
                    const std::size_t pixel = grid.index(x, y);
                    std::vector<SamplePosition>& samples =
                        frame.pixels[static_cast<std::size_t>(y) * frame.width + x];
                    for (std::uint32_t i = 0; i < grid.count[pixel]; ++i) {
                        const std::size_t slot = grid.begin[pixel] + i;
                        samples.push_back({block.x(slot), block.y(slot), tracer.time(slot)});
                    }
                }
        }
    };
    std::vector<std::thread> workers;
    for (int i = 1; i < threads; ++i)
        workers.emplace_back(worker, i);
    worker(0);
    for (std::thread& w : workers)
        w.join();
    return frame;
}

bool on_lattice(const std::vector<int>& lattice, int v) {
    return std::find(lattice.begin(), lattice.end(), v) != lattice.end();
}

TEST(Lattice, EverySpacingthPixelAndTheLast) {
    EXPECT_EQ(lattice_coordinates(0, 10, 4), (std::vector<int>{0, 4, 8, 9}));
    EXPECT_EQ(lattice_coordinates(0, 9, 4), (std::vector<int>{0, 4, 8}));
    EXPECT_EQ(lattice_coordinates(3, 10, 2), (std::vector<int>{3, 5, 7, 9}));
    EXPECT_EQ(lattice_coordinates(0, 1, 4), (std::vector<int>{0}));
    const Sampler sampler(settings_for(-2, 0, {0, 0, 11, 6}), 0);
    EXPECT_EQ(sampler.lattice_columns(-2), (std::vector<int>{0, 4, 8, 10}));
    EXPECT_EQ(sampler.lattice_rows(-2), (std::vector<int>{0, 4, 5}));
    EXPECT_EQ(sampler.lattice_columns(-1), (std::vector<int>{0, 2, 4, 6, 8, 10}));
}

TEST(SamplePosition, CellCentresWithoutJitter) {
    const PatternParams pattern;
    for (int level = 0; level <= 3; ++level) {
        const int side = 1 << level;
        ASSERT_EQ(samples_at_level(level), side * side);
        for (int i = 0; i < side * side; ++i) {
            const SamplePosition p = sample_position(5, 7, level, i, pattern);
            EXPECT_FLOAT_EQ(p.x, 5.0f + (static_cast<float>(i % side) + 0.5f) / side);
            EXPECT_FLOAT_EQ(p.y, 7.0f + (static_cast<float>(i / side) + 0.5f) / side);
            EXPECT_EQ(p.time, 0.0f);
        }
    }
}

TEST(SamplePosition, JitterMovesWithinHalfTheFactorOfTheCell) {
    for (float jitter : {0.5f, 1.0f}) {
        PatternParams pattern;
        pattern.jitter = jitter;
        bool moved = false;
        for (int level = 0; level <= 2; ++level) {
            const int side = 1 << level;
            const float cell = 1.0f / static_cast<float>(side);
            for (int i = 0; i < side * side; ++i) {
                const SamplePosition p = sample_position(3, 2, level, i, pattern);
                const float cx = 3.0f + (static_cast<float>(i % side) + 0.5f) * cell;
                const float cy = 2.0f + (static_cast<float>(i / side) + 0.5f) * cell;
                EXPECT_LE(std::fabs(p.x - cx), jitter / 2 * cell + 1e-6f);
                EXPECT_LE(std::fabs(p.y - cy), jitter / 2 * cell + 1e-6f);
                moved = moved || p.x != cx || p.y != cy;
            }
        }
        EXPECT_TRUE(moved);
    }
}

TEST(SamplePosition, ShutterTimesStayInTheInterval) {
    const PatternParams blur = pattern_for({0.0f, true, 0.2f, 0.7f, true, 1});
    EXPECT_EQ(blur.shutter_open, 0.2f);
    EXPECT_EQ(blur.shutter_close, 0.7f);
    float earliest = 1.0f, latest = 0.0f;
    for (int py = 0; py < 8; ++py)
        for (int i = 0; i < 16; ++i) {
            const SamplePosition p = sample_position(1, py, 2, i, blur);
            EXPECT_GE(p.time, 0.2f);
            EXPECT_LE(p.time, 0.7f);
            earliest = std::min(earliest, p.time);
            latest = std::max(latest, p.time);
        }
    EXPECT_LT(earliest, 0.3f);  // spread over the interval, not one instant
    EXPECT_GT(latest, 0.6f);
    // Without blur every sample is at one instant: the delay with motion on, else 0.
    EXPECT_EQ(sample_position(1, 1, 1, 3, pattern_for({0.0f, true, 0.4f, 0.4f, true, 1})).time,
              0.4f);
    EXPECT_EQ(sample_position(1, 1, 1, 3, pattern_for({0.0f, false, 0.2f, 0.7f, true, 1})).time,
              0.0f);
}

TEST(SamplePosition, SamplelockKeepsPositionsFromFrameToFrame) {
    auto positions = [](bool samplelock, int frame) {
        const PatternParams pattern = pattern_for({1.0f, true, 0.0f, 1.0f, samplelock, frame});
        std::vector<SamplePosition> all;
        for (int i = 0; i < 16; ++i)
            all.push_back(sample_position(4, 9, 2, i, pattern));
        return all;
    };
    EXPECT_EQ(pattern_for({1.0f, false, 0, 0, true, 7}).frame_seed, 0u);
    EXPECT_EQ(pattern_for({1.0f, false, 0, 0, false, 7}).frame_seed, 7u);
    EXPECT_TRUE(same(positions(true, 1), positions(true, 2)));
    EXPECT_TRUE(same(positions(false, 3), positions(false, 3)));
    const std::vector<SamplePosition> one = positions(false, 1), two = positions(false, 2);
    int differ = 0;
    for (std::size_t i = 0; i < one.size(); ++i)
        differ += !same(one[i], two[i]);
    EXPECT_GE(differ, 15);
}

TEST(ContrastRange, ExceedsOnlyBeyondTheContrastOfSomeChannel) {
    const std::array<float, 4> contrast = {0.1f, 0.2f, 0.3f, 0.4f};
    const float base[4] = {0.5f, 0.5f, 0.5f, 0.5f};
    ContrastRange empty;
    EXPECT_FALSE(empty.exceeds(contrast));
    for (int channel = 0; channel < 4; ++channel) {
        float within[4] = {0.5f, 0.5f, 0.5f, 0.5f}, beyond[4] = {0.5f, 0.5f, 0.5f, 0.5f};
        within[channel] += contrast[channel] * 0.9f;
        beyond[channel] += contrast[channel] * 1.1f;
        ContrastRange near, far;
        near.add(base, 0, false);
        near.add(within, 0, false);
        far.add(base, 0, false);
        far.add(beyond, 0, false);
        EXPECT_FALSE(near.exceeds(contrast)) << channel;
        EXPECT_TRUE(far.exceeds(contrast)) << channel;
    }
    ContrastRange labels, ignored;
    labels.add(base, 1, true);
    labels.add(base, 2, true);
    ignored.add(base, 1, false);
    ignored.add(base, 2, false);
    EXPECT_TRUE(labels.exceeds(contrast));
    EXPECT_FALSE(ignored.exceeds(contrast));
}

TEST(SamplerUnit, FineLevelsGiveEveryPixelItsGrid) {
    for (int level : {0, 1, 2}) {
        const Frame frame = sample_frame(settings_for(level, level, {0, 0, 13, 9}), flat);
        for (int y = 0; y < 9; ++y)
            for (int x = 0; x < 13; ++x) {
                const std::vector<SamplePosition>& samples = frame.at(x, y);
                ASSERT_EQ(samples.size(), static_cast<std::size_t>(samples_at_level(level)));
                for (int i = 0; i < samples_at_level(level); ++i) {
                    EXPECT_TRUE(same(samples[i], sample_position(x, y, level, i, PatternParams{})));
                }
            }
    }
}

TEST(SamplerUnit, NegativeLevelsSampleTheLatticeOnly) {
    // A flat image never refines, so `samples -k 0` keeps exactly the coarse lattice, whose
    // pixels hold their centre sample; the window need not start at the origin.
    for (int level : {-1, -2, -3}) {
        const fb::PixelRect window{3, 2, 22, 15};
        const Frame frame = sample_frame(settings_for(level, 0, window), flat);
        const std::vector<int> columns = lattice_coordinates(3, 22, 1 << -level);
        const std::vector<int> rows = lattice_coordinates(2, 15, 1 << -level);
        for (int y = window.y0; y < window.y1; ++y)
            for (int x = window.x0; x < window.x1; ++x) {
                const bool lattice = on_lattice(columns, x) && on_lattice(rows, y);
                ASSERT_EQ(frame.count(x, y), lattice ? 1u : 0u) << x << "," << y;
                if (lattice) {
                    EXPECT_TRUE(
                        same(frame.at(x, y)[0], sample_position(x, y, 0, 0, PatternParams{})));
                }
            }
        EXPECT_EQ(frame.count(21, 14), 1u);  // the last row and column are always sampled
    }
}

TEST(SamplerUnit, RefinesAtAnEdgeAndNowhereElse) {
    const Frame frame = sample_frame(settings_for(-2, 1, {0, 0, 32, 24}), edge_at_12);
    const std::vector<int> lattice_x = lattice_coordinates(0, 32, 4);
    const std::vector<int> lattice_y = lattice_coordinates(0, 24, 4);
    for (int y = 0; y < 24; ++y) {
        // The two pixels either side of the edge differ from their neighbour: the maximum.
        EXPECT_EQ(frame.count(11, y), 4u) << y;
        EXPECT_EQ(frame.count(12, y), 4u) << y;
        // Away from the edge only the coarse lattice is sampled.
        for (int x : {0, 1, 2, 3, 4, 5, 17, 18, 20, 21, 30, 31}) {
            const bool lattice = on_lattice(lattice_x, x) && on_lattice(lattice_y, y);
            EXPECT_EQ(frame.count(x, y), lattice ? 1u : 0u) << x << "," << y;
        }
    }
}

TEST(SamplerUnit, ContrastAtTheStepDoesNotRefine) {
    // The edge's step is exactly 1: a contrast of 1 is not exceeded, so the lattice stays.
    SamplerSettings settings = settings_for(-2, 1, {0, 0, 32, 24});
    settings.contrast = {1.0f, 1.0f, 1.0f, 1.0f};
    const Frame frame = sample_frame(settings, edge_at_12);
    const Frame lattice = sample_frame(settings_for(-2, -2, {0, 0, 32, 24}), flat);
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x)
            EXPECT_EQ(frame.count(x, y), lattice.count(x, y)) << x << "," << y;
}

TEST(SamplerUnit, LabelsRefineOnlyWhenAsked) {
    // Colour flat, labels 1 | 2 at x = 12.
    const Image labels_only = [](float x, float y) {
        Texel t = edge_at_12(x, y);
        t.rgba = {0.5f, 0.5f, 0.5f, 1.0f};
        return t;
    };
    SamplerSettings settings = settings_for(-2, 1, {0, 0, 32, 24});
    const Frame without = sample_frame(settings, labels_only);
    settings.refine_on_labels = true;
    const Frame with = sample_frame(settings, labels_only);
    EXPECT_EQ(without.count(11, 5), 0u);
    EXPECT_EQ(with.count(11, 5), 4u);
    EXPECT_EQ(with.count(12, 5), 4u);
}

TEST(SamplerUnit, CountsArePowersOfFourWithinTheLevels) {
    SamplerSettings settings = settings_for(0, 3, {0, 0, 32, 24});
    settings.pattern.jitter = 1.0f;
    const Frame frame = sample_frame(settings, disc);
    std::size_t at_max = 0, at_min = 0;
    for (int y = 0; y < 24; ++y)
        for (int x = 0; x < 32; ++x) {
            const std::size_t count = frame.count(x, y);
            EXPECT_TRUE(count == 1 || count == 4 || count == 16 || count == 64) << count;
            at_max += count == 64;
            at_min += count == 1;
        }
    EXPECT_GT(at_max, 20u);   // the disc's rim
    EXPECT_GT(at_min, 500u);  // flat inside and outside
}

TEST(SamplerUnit, TracesEachSampleOnceAndBatchesByDecision) {
    const Sampler sampler(settings_for(-2, 2, {0, 0, 32, 24}), 0);
    SamplerScratch scratch;
    fb::SampleBlock block = configured_block();
    fb::PixelGrid grid;
    ImageTracer tracer(disc);
    sampler.sample_tile({8, 8, 16, 16}, scratch, block, tracer, grid);
    EXPECT_EQ(tracer.traced(), block.size());  // every appended slot filled, none twice
    EXPECT_GT(tracer.batches(), 2u);           // decisions need their samples traced first
}

TEST(SamplerUnit, SameSamplesForAnyTileSizeOrderOrThreadCount) {
    SamplerSettings settings = settings_for(-2, 2, {0, 0, 37, 29});
    settings.pattern = pattern_for({1.0f, true, 0.1f, 0.9f, true, 1});
    settings.refine_on_labels = true;
    for (const Image& image : {Image(disc), Image(edge_at_12)}) {
        const Frame reference = sample_frame(settings, image, 8);
        const auto expect_same = [&](const Frame& other, const char* what) {
            for (std::size_t p = 0; p < reference.pixels.size(); ++p) {
                ASSERT_TRUE(same(other.pixels[p], reference.pixels[p])) << what << ", pixel " << p;
            }
        };
        expect_same(sample_frame(settings, image, 8), "again");
        expect_same(sample_frame(settings, image, 32), "tile 32");
        expect_same(sample_frame(settings, image, 5), "tile 5");
        expect_same(sample_frame(settings, image, 8, true), "reversed");
        expect_same(sample_frame(settings, image, 8, false, 3), "3 threads");
        expect_same(sample_frame(settings, image, 6, true, 4), "tile 6, reversed, 4 threads");
        // A wider filter halo samples more border, not different pixels.
        expect_same(sample_frame(settings, image, 8, false, 1, 2), "halo 2");
    }
}

}  // namespace
}  // namespace fbtrace::render
