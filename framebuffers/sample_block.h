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
    int user_components(int buffer) const { return user_components_[buffer]; }
    bool user_integer(int buffer) const { return user_integer_[buffer]; }

    // Column access; index i is a sample.
    float& x(std::size_t i) { return x_[i]; }
    float& y(std::size_t i) { return y_[i]; }
    float x(std::size_t i) const { return x_[i]; }
    float y(std::size_t i) const { return y_[i]; }
    float* rgba(std::size_t i) { return &rgba_[4 * i]; }
    const float* rgba(std::size_t i) const { return &rgba_[4 * i]; }
    float& z(std::size_t i) { return z_[i]; }
    float z(std::size_t i) const { return z_[i]; }
    float* n(std::size_t i) { return &n_[3 * i]; }
    const float* n(std::size_t i) const { return &n_[3 * i]; }
    float* m(std::size_t i) { return &m_[3 * i]; }
    const float* m(std::size_t i) const { return &m_[3 * i]; }
    std::uint32_t& tag(std::size_t i) { return tag_[i]; }
    std::uint32_t tag(std::size_t i) const { return tag_[i]; }
    /// User buffer `b`: float components (user_components(b) per sample).
    float* user(int b, std::size_t i) {
        return &user_f_[b][static_cast<std::size_t>(user_components_[b]) * i];
    }
    const float* user(int b, std::size_t i) const {
        return &user_f_[b][static_cast<std::size_t>(user_components_[b]) * i];
    }
    /// User buffer `b` declared with an integer type (tag): one uint32 per sample.
    std::uint32_t& user_u(int b, std::size_t i) { return user_u_[b][i]; }
    std::uint32_t user_u(int b, std::size_t i) const { return user_u_[b][i]; }

    /// Bytes reserved by all columns (memory benchmarks).
    std::size_t capacity_bytes() const;

  private:
    void grow(std::size_t n);

    SampleChannels channels_;
    std::size_t size_ = 0;
    std::size_t capacity_ = 0;
    std::vector<float> x_, y_, rgba_, z_, n_, m_;
    std::vector<std::uint32_t> tag_;
    std::array<std::vector<float>, kUserBufferCount> user_f_;
    std::array<std::vector<std::uint32_t>, kUserBufferCount> user_u_;
    std::array<int, kUserBufferCount> user_components_{};
    std::array<bool, kUserBufferCount> user_integer_{};
};

}  // namespace fbtrace::fb
