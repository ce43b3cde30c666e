// Sampler: one tile's samples level by level — the coarse quadtree over the lattice, the
// first fine level, contrast-driven refinement — gathered in batches that a tracer fills.
#include "renderer/sampler.h"

#include <cmath>

namespace fbtrace::render {
namespace {

constexpr std::int8_t kUnsampled = -128;
constexpr std::int8_t kCoarse = -1;  // one centre sample, from the coarse lattice; final

// The four neighbours whose samples a fine-level pixel is compared with.
constexpr int kNeighbourDx[4] = {-1, 1, 0, 0};
constexpr int kNeighbourDy[4] = {0, 0, -1, 1};

// Visits the pixels of `r` in 4×4 blocks so consecutive requests are close together.
template <class Fn>
void for_each_blocked(const fb::PixelRect& r, Fn&& fn) {
    for (int by = r.y0; by < r.y1; by += 4)
        for (int bx = r.x0; bx < r.x1; bx += 4)
            for (int y = by; y < std::min(by + 4, r.y1); ++y)
                for (int x = bx; x < std::min(bx + 4, r.x1); ++x)
                    fn(x, y);
}

// `r` grown by `n` pixels on every side, clipped to `window`.
fb::PixelRect grown_within(const fb::PixelRect& r, int n, const fb::PixelRect& window) {
    return fb::PixelRect{std::max(window.x0, r.x0 - n), std::max(window.y0, r.y0 - n),
                         std::min(window.x1, r.x1 + n), std::min(window.y1, r.y1 + n)};
}

// The lattice intervals [v[i], v[i+1]] inside [lo, hi] that overlap the zone's
// [zone_lo, zone_hi]: v is sorted, so the search starts at the first candidate and stops at
// the first interval past either end (a tile never walks the whole window's lattice).
void lattice_spans(const std::vector<int>& v, int lo, int hi, int zone_lo, int zone_hi,
                   std::vector<std::pair<int, int>>& spans) {
    spans.clear();
    if (v.size() == 1) {
        if (v[0] >= lo && v[0] <= hi && v[0] >= zone_lo && v[0] <= zone_hi)
            spans.push_back({v[0], v[0]});
        return;
    }
    const auto first_at_least = [&](int value) {
        return static_cast<std::size_t>(std::lower_bound(v.begin(), v.end(), value) - v.begin());
    };
    const std::size_t by_zone = first_at_least(zone_lo);
    std::size_t i = std::max(first_at_least(lo), by_zone > 0 ? by_zone - 1 : 0);
    for (; i + 1 < v.size() && v[i] <= zone_hi && v[i + 1] <= hi; ++i)
        spans.push_back({v[i], v[i + 1]});
}

// One tile's sampling. The zone is the tile grown by the resolve's reach (pad and filter
// halo): its pixels get final samples. The area, one lattice spacing (or one pixel) wider,
// also holds the neighbours' sets that refinement decisions compare with.
class TileSampling {
  public:
    TileSampling(const Sampler& sampler, const fb::PixelRect& tile, SamplerScratch& scratch,
                 fb::SampleBlock& block, BatchTracer& tracer, fb::PixelGrid& grid);

    // Samples the coarse or first level, refines level by level, and fills the grid.
    void run();

  private:
    std::size_t at(int x, int y) const {
        return static_cast<std::size_t>(y - scratch_.area.y0) *
                   static_cast<std::size_t>(scratch_.area.width()) +
               static_cast<std::size_t>(x - scratch_.area.x0);
    }
    std::size_t set_index(int x, int y, int level) const {
        return at(x, y) * static_cast<std::size_t>(scratch_.levels) +
               static_cast<std::size_t>(level);
    }
    std::int8_t& level_of(int x, int y) { return scratch_.level[at(x, y)]; }

    void request_set(int x, int y, int level);
    void flush();
    void add_samples(ContrastRange& range, std::int32_t first, int count) const;

    void sample_coarse_levels();
    void add_cells(int level, const fb::LatticeCell& bound, std::vector<fb::LatticeCell>& out);
    void request_corners(const std::vector<fb::LatticeCell>& cells);
    bool corners_differ(const fb::LatticeCell& cell) const;
    void sample_cell_pixels(const fb::LatticeCell& cell);
    void bridge_leaf(const fb::LatticeCell& cell);

    void sample_first_level();
    bool refine_level(int level);
    bool needs_refinement(int x, int y, int level) const;
    void hand_over();

    const Sampler& sampler_;
    const SamplerSettings& settings_;
    SamplerScratch& scratch_;
    fb::SampleBlock& block_;
    BatchTracer& tracer_;
    fb::PixelGrid& grid_;
    fb::PixelRect zone_;
};

TileSampling::TileSampling(const Sampler& sampler, const fb::PixelRect& tile,
                           SamplerScratch& scratch, fb::SampleBlock& block, BatchTracer& tracer,
                           fb::PixelGrid& grid)
    : sampler_(sampler),
      settings_(sampler.settings()),
      scratch_(scratch),
      block_(block),
      tracer_(tracer),
      grid_(grid) {
    const int min = settings_.min_level;
    const int max = settings_.max_level;
    const bool fine_adaptive = max > std::max(min, 0);
    const int spacing = min < 0 ? 1 << -min : 1;
    zone_ = grown_within(tile, sampler.pad() + sampler.filter_halo(), settings_.window);
    scratch_.area = grown_within(zone_, std::max(min < 0 ? spacing : 0, fine_adaptive ? 1 : 0),
                                 settings_.window);
    scratch_.levels = std::max(max, 0) + 1;
    const std::size_t pixels =
        static_cast<std::size_t>(scratch_.area.width()) * scratch_.area.height();
    scratch_.level.assign(pixels, kUnsampled);
    scratch_.sets.assign(pixels * static_cast<std::size_t>(scratch_.levels), -1);
    block_.clear();
    scratch_.requests.clear();
    grid_.reset(zone_, min < 0);
}

void TileSampling::run() {
    const int min = settings_.min_level;
    if (min < 0)
        sample_coarse_levels();
    else
        sample_first_level();
    for (int level = std::max(min, 0); level < settings_.max_level && refine_level(level);
         ++level) {
    }
    hand_over();
}

// Requests the 4^level samples of pixel (x, y) at `level`, unless it has them already.
void TileSampling::request_set(int x, int y, int level) {
    std::int32_t& first = scratch_.sets[set_index(x, y, level)];
    if (first >= 0) return;
    const int count = samples_at_level(level);
    first = static_cast<std::int32_t>(block_.append(static_cast<std::size_t>(count)));
    for (int i = 0; i < count; ++i) {
        const SamplePosition p = sample_position(x, y, level, i, settings_.pattern);
        scratch_.requests.push_back({p.x, p.y, p.time, static_cast<std::uint32_t>(first + i)});
    }
}

// Has the gathered requests traced: the decisions that follow read their values.
void TileSampling::flush() {
    if (!scratch_.requests.empty())
        tracer_.trace(scratch_.requests.data(), scratch_.requests.size(), block_);
    scratch_.requests.clear();
}

void TileSampling::add_samples(ContrastRange& range, std::int32_t first, int count) const {
    const bool labels = settings_.refine_on_labels;
    for (int i = 0; i < count; ++i) {
        const auto slot = static_cast<std::size_t>(first + i);
        range.add(block_.rgba(slot), labels ? block_.tag(slot) : 0u, labels);
    }
}

// Coarse levels: a quadtree over the lattice; a cell splits when its corners differ. A split
// cell of level -1 has every pixel sampled at level 0; a leaf bridges its pixels from its
// corners.
void TileSampling::sample_coarse_levels() {
    const fb::PixelRect& window = settings_.window;
    scratch_.cells.clear();
    add_cells(settings_.min_level, {window.x0, window.y0, window.x1 - 1, window.y1 - 1},
              scratch_.cells);
    for (int level = settings_.min_level; !scratch_.cells.empty(); ++level) {
        request_corners(scratch_.cells);
        flush();
        scratch_.next_cells.clear();
        for (const fb::LatticeCell& cell : scratch_.cells) {
            const bool split = level < settings_.max_level && corners_differ(cell);
            if (!split)
                bridge_leaf(cell);
            else if (level + 1 < 0)
                add_cells(level + 1, cell, scratch_.next_cells);
            else
                sample_cell_pixels(cell);
        }
        flush();
        std::swap(scratch_.cells, scratch_.next_cells);
    }
}

// Appends the cells of coarse `level` inside `bound` that overlap the zone.
void TileSampling::add_cells(int level, const fb::LatticeCell& bound,
                             std::vector<fb::LatticeCell>& out) {
    lattice_spans(sampler_.lattice_columns(level), bound.x0, bound.x1, zone_.x0, zone_.x1 - 1,
                  scratch_.column_spans);
    lattice_spans(sampler_.lattice_rows(level), bound.y0, bound.y1, zone_.y0, zone_.y1 - 1,
                  scratch_.row_spans);
    for (auto [y0, y1] : scratch_.row_spans)
        for (auto [x0, x1] : scratch_.column_spans) {
            const bool overlaps =
                x0 <= zone_.x1 - 1 && x1 >= zone_.x0 && y0 <= zone_.y1 - 1 && y1 >= zone_.y0;
            if (overlaps) out.push_back({x0, y0, x1, y1});
        }
}

// Every corner of `cells` gets its centre sample; it is final unless refinement adds more.
void TileSampling::request_corners(const std::vector<fb::LatticeCell>& cells) {
    for (const fb::LatticeCell& cell : cells)
        for (int y : {cell.y0, cell.y1})
            for (int x : {cell.x0, cell.x1}) {
                request_set(x, y, 0);
                std::int8_t& level = level_of(x, y);
                if (level == kUnsampled) level = kCoarse;
            }
}

bool TileSampling::corners_differ(const fb::LatticeCell& cell) const {
    ContrastRange range;
    for (int y : {cell.y0, cell.y1})
        for (int x : {cell.x0, cell.x1})
            add_samples(range, scratch_.sets[set_index(x, y, 0)], 1);
    return range.exceeds(settings_.contrast);
}

// A split cell of level -1: every pixel of the closed cell gets its centre sample.
void TileSampling::sample_cell_pixels(const fb::LatticeCell& cell) {
    for (int y = std::max(cell.y0, zone_.y0); y <= std::min(cell.y1, zone_.y1 - 1); ++y)
        for (int x = std::max(cell.x0, zone_.x0); x <= std::min(cell.x1, zone_.x1 - 1); ++x) {
            request_set(x, y, 0);
            level_of(x, y) = 0;
        }
}

// A leaf: its half-open pixels (closed at the window's last row and column) bridge from its
// corners.
void TileSampling::bridge_leaf(const fb::LatticeCell& cell) {
    const fb::PixelRect& window = settings_.window;
    const int x_end = cell.x1 == window.x1 - 1 ? cell.x1 + 1 : cell.x1;
    const int y_end = cell.y1 == window.y1 - 1 ? cell.y1 + 1 : cell.y1;
    for (int y = std::max(cell.y0, zone_.y0); y < std::min(std::max(y_end, cell.y0 + 1), zone_.y1);
         ++y)
        for (int x = std::max(cell.x0, zone_.x0);
             x < std::min(std::max(x_end, cell.x0 + 1), zone_.x1); ++x)
            grid_.cell[grid_.index(x, y)] = cell;
}

// Every pixel starts at level min ≥ 0: one block of slots, requests written in place.
void TileSampling::sample_first_level() {
    const int min = settings_.min_level;
    const int count = samples_at_level(min);
    const std::size_t total = static_cast<std::size_t>(zone_.width()) * zone_.height() * count;
    auto slot = static_cast<std::uint32_t>(block_.append(total));
    scratch_.requests.resize(total);
    SampleRequest* request = scratch_.requests.data();
    for_each_blocked(zone_, [&](int x, int y) {
        scratch_.sets[set_index(x, y, min)] = static_cast<std::int32_t>(slot);
        level_of(x, y) = static_cast<std::int8_t>(min);
        for (int i = 0; i < count; ++i) {
            const SamplePosition p = sample_position(x, y, min, i, settings_.pattern);
            *request++ = {p.x, p.y, p.time, slot++};
        }
    });
    flush();
}

// Levels >= 0: a pixel refines when its samples, or they and its 4 neighbours' samples at the
// same level, differ by more than the contrast. Neighbours' sets are computed on demand, so a
// pixel's level depends only on its neighbourhood's deterministic samples. False when no
// pixel is at `level`.
bool TileSampling::refine_level(int level) {
    scratch_.candidates.clear();
    for_each_blocked(zone_, [&](int x, int y) {
        if (level_of(x, y) == level) scratch_.candidates.push_back({x, y});
    });
    if (scratch_.candidates.empty()) return false;
    for (auto [x, y] : scratch_.candidates)
        for (int d = 0; d < 4; ++d) {
            const int nx = x + kNeighbourDx[d], ny = y + kNeighbourDy[d];
            if (scratch_.area.contains(nx, ny)) request_set(nx, ny, level);
        }
    flush();
    scratch_.refined.clear();
    for (auto [x, y] : scratch_.candidates)
        if (needs_refinement(x, y, level)) scratch_.refined.push_back({x, y});
    for (auto [x, y] : scratch_.refined) {
        request_set(x, y, level + 1);
        level_of(x, y) = static_cast<std::int8_t>(level + 1);
    }
    flush();
    return true;
}

bool TileSampling::needs_refinement(int x, int y, int level) const {
    const int count = samples_at_level(level);
    ContrastRange range;
    add_samples(range, scratch_.sets[set_index(x, y, level)], count);
    for (int d = 0; d < 4; ++d) {
        const int nx = x + kNeighbourDx[d], ny = y + kNeighbourDy[d];
        if (scratch_.area.contains(nx, ny))
            add_samples(range, scratch_.sets[set_index(nx, ny, level)], count);
    }
    return range.exceeds(settings_.contrast);
}

// Tells the resolve which samples each pixel of the zone holds: its set at its final level.
void TileSampling::hand_over() {
    for (int y = zone_.y0; y < zone_.y1; ++y)
        for (int x = zone_.x0; x < zone_.x1; ++x) {
            const std::int8_t final_level = scratch_.level[at(x, y)];
            if (final_level == kUnsampled) continue;
            const int level = std::max<int>(final_level, 0);
            const std::size_t pixel = grid_.index(x, y);
            grid_.begin[pixel] = static_cast<std::uint32_t>(scratch_.sets[set_index(x, y, level)]);
            grid_.count[pixel] = static_cast<std::uint32_t>(samples_at_level(level));
        }
}

}  // namespace

PatternParams pattern_for(const PatternOptions& options) {
    PatternParams pattern;
    pattern.jitter = options.jitter;
    if (options.motion && options.shutter_close > options.shutter_delay) {
        pattern.shutter_open = options.shutter_delay;
        pattern.shutter_close = options.shutter_close;
    } else {
        pattern.shutter_open = pattern.shutter_close =
            options.motion ? options.shutter_delay : 0.0f;
    }
    pattern.frame_seed = options.samplelock ? 0u : static_cast<std::uint32_t>(options.frame);
    return pattern;
}

std::vector<int> lattice_coordinates(int lo, int hi, int spacing) {
    std::vector<int> coordinates;
    for (int x = lo; x < hi; x += spacing)
        coordinates.push_back(x);
    if (coordinates.empty() || coordinates.back() != hi - 1) coordinates.push_back(hi - 1);
    return coordinates;
}

Sampler::Sampler(const SamplerSettings& settings, int filter_halo)
    : settings_(settings), filter_halo_(filter_halo) {
    settings_.max_level = std::max(settings_.max_level, settings_.min_level);
    settings_.pattern.jitter = std::clamp(settings_.pattern.jitter, 0.0f, 1.0f);
    const fb::PixelRect& window = settings_.window;
    if (settings_.min_level < 0) {
        const int spacing = 1 << -settings_.min_level;
        pad_ = static_cast<int>(std::ceil(spacing * std::sqrt(2.0))) + 1;
        for (int level = settings_.min_level; level < 0; ++level) {
            columns_.push_back(lattice_coordinates(window.x0, window.x1, 1 << -level));
            rows_.push_back(lattice_coordinates(window.y0, window.y1, 1 << -level));
        }
    }
}

const std::vector<int>& Sampler::lattice_columns(int level) const {
    return columns_[static_cast<std::size_t>(level - settings_.min_level)];
}

const std::vector<int>& Sampler::lattice_rows(int level) const {
    return rows_[static_cast<std::size_t>(level - settings_.min_level)];
}

void Sampler::sample_tile(const fb::PixelRect& tile, SamplerScratch& scratch,
                          fb::SampleBlock& block, BatchTracer& tracer, fb::PixelGrid& grid) const {
    TileSampling(*this, tile, scratch, block, tracer, grid).run();
}

}  // namespace fbtrace::render
