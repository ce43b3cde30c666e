// SampleBlock: the samples of one tile (and its borders), column by column, holding only
// the channels the plan asks for.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "framebuffers/plan.h"

namespace fbtrace::fb {

/// Structure-of-arrays sample storage. Columns exist only for the channels in `channels`;
/// a tile reuses one block (clear() keeps capacity), so memory is bounded by the tile.
class SampleBlock {
  public:
    /// Chooses the columns: colour and alpha always; z, n, m, tag and user buffers as asked.
    void configure(const SampleChannels& channels, const Plan& plan);

    /// Drops all samples, keeping the columns and their capacity.
    void clear() { size_ = 0; }
    /// Appends `n` samples whose columns the caller must fill (every configured column of
    /// every sample, hit or not); returns the index of the first.
    std::size_t append(std::size_t n) {
        const std::size_t first = size_;
        if (size_ + n > capacity_) grow(size_ + n > 2 * capacity_ ? size_ + n : 2 * capacity_);
        size_ += n;
        return first;
    }
    std::size_t size() const { return size_; }
    /// Samples the columns can hold without growing.
    std::size_t capacity() const { return capacity_; }

    const SampleChannels& channels() const { return channels_; }
    /// Components per sample of buffer `b`'s column (0: the block has none).
    int components(BufferId b) const { return components_[index_of(b)]; }
    /// Whether buffer `b`'s column holds uint32 labels.
    bool holds_labels(BufferId b) const { return labels_of_[index_of(b)]; }
    int user_components(int buffer) const { return components(user_buffer(buffer)); }
    bool user_integer(int buffer) const { return holds_labels(user_buffer(buffer)); }

    // Column access; index i is a sample.
    float& x(std::size_t i) { return x_[i]; }
    float& y(std::size_t i) { return y_[i]; }
    float x(std::size_t i) const { return x_[i]; }
    float y(std::size_t i) const { return y_[i]; }
    /// The sample's time in the shutter interval (only when channels().kept).
    float& time(std::size_t i) { return time_[i]; }
    float time(std::size_t i) const { return time_[i]; }
    /// The float components of buffer `b` for sample i.
    float* values(BufferId b, std::size_t i) {
        return &values_[index_of(b)][static_cast<std::size_t>(components_[index_of(b)]) * i];
    }
    const float* values(BufferId b, std::size_t i) const {
        return &values_[index_of(b)][static_cast<std::size_t>(components_[index_of(b)]) * i];
    }
    /// The label of buffer `b` (one uint32) for sample i.
    std::uint32_t& label(BufferId b, std::size_t i) { return labels_[index_of(b)][i]; }
    std::uint32_t label(BufferId b, std::size_t i) const { return labels_[index_of(b)][i]; }

    float* rgba(std::size_t i) { return values(BufferId::kRgba, i); }
    const float* rgba(std::size_t i) const { return values(BufferId::kRgba, i); }
    float& z(std::size_t i) { return *values(BufferId::kZ, i); }
    float z(std::size_t i) const { return *values(BufferId::kZ, i); }
    float* n(std::size_t i) { return values(BufferId::kN, i); }
    const float* n(std::size_t i) const { return values(BufferId::kN, i); }
    float* m(std::size_t i) { return values(BufferId::kM, i); }
    const float* m(std::size_t i) const { return values(BufferId::kM, i); }
    std::uint32_t& tag(std::size_t i) { return label(BufferId::kTag, i); }
    std::uint32_t tag(std::size_t i) const { return label(BufferId::kTag, i); }
    /// User buffer `b`: float components (user_components(b) per sample).
    float* user(int b, std::size_t i) { return values(user_buffer(b), i); }
    const float* user(int b, std::size_t i) const { return values(user_buffer(b), i); }
    /// User buffer `b` declared with an integer type (tag): one uint32 per sample.
    std::uint32_t& user_u(int b, std::size_t i) { return label(user_buffer(b), i); }
    std::uint32_t user_u(int b, std::size_t i) const { return label(user_buffer(b), i); }

    /// Bytes one sample takes in the columns `configure(channels, plan)` would choose.
    static std::size_t bytes_per_sample(const SampleChannels& channels, const Plan& plan);

    /// Bytes reserved by all columns (memory benchmarks).
    std::size_t capacity_bytes() const;

  private:
    void grow(std::size_t n);
    /// components_ and labels_of_ from channels_ and the plan's user buffers.
    void choose_columns(const Plan& plan);

    SampleChannels channels_;
    std::size_t size_ = 0;
    std::size_t capacity_ = 0;
    std::vector<float> x_, y_;
    std::vector<float> time_;  // only when channels_.kept
    // One column per buffer kind with a sample column, indexed by BufferId: float components
    // or one label per sample (buffer_kind.h).
    std::array<std::vector<float>, kBufferCount> values_;
    std::array<std::vector<std::uint32_t>, kBufferCount> labels_;
    std::array<int, kBufferCount> components_{};
    std::array<bool, kBufferCount> labels_of_{};
};

}  // namespace fbtrace::fb
