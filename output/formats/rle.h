// Run-length planning shared by the hand-written RLE writers (RLA, SGI, Softimage PIC, Alias
// PIX, Maya IFF): where runs and literal stretches go. Each format spells the packets its own way.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "framebuffers/typed_image.h"

namespace fbtrace::output {

/// `length` values from `start`: one value repeated (a run) or values copied as they are.
struct RlePacket {
    bool run;
    std::size_t start;
    std::size_t length;
};

/// Literal packets of at most `max_literal` values for [from, to).
inline void push_literals(std::size_t from, std::size_t to, std::size_t max_literal,
                          std::vector<RlePacket>& packets) {
    for (std::size_t at = from; at < to; at += max_literal)
        packets.push_back({false, at, std::min(max_literal, to - at)});
}

/// Splits values 0 … n−1 into packets. Every stretch of two or more equal values becomes runs
/// of at most `max_run` (a remainder of one value joins the literal that follows); everything
/// else goes into literals of at most `max_literal`. `equal(i, j)` compares values i and j.
template <typename Equal>
void plan_rle(std::size_t n, std::size_t max_run, std::size_t max_literal, Equal equal,
              std::vector<RlePacket>& packets) {
    packets.clear();
    const auto flush_literal = [&](std::size_t from, std::size_t to) {
        push_literals(from, to, max_literal, packets);
    };
    std::size_t literal_start = 0;
    std::size_t i = 0;
    while (i < n) {
        std::size_t j = i + 1;
        while (j < n && j - i < max_run && equal(i, j))
            ++j;
        if (j - i < 2) {
            ++i;
            continue;
        }
        flush_literal(literal_start, i);
        packets.push_back({true, i, j - i});
        i = j;
        literal_start = j;
    }
    flush_literal(literal_start, n);
}

namespace rle_detail {

/// Eight bytes from `p` as one little-endian word.
inline std::uint64_t load8(const std::uint8_t* p) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    if constexpr (std::endian::native == std::endian::big) v = __builtin_bswap64(v);
    return v;
}

/// The index (0 … 7) of the lowest zero byte of `x`, or 8 if none.
inline std::size_t first_zero_byte(std::uint64_t x) {
    constexpr std::uint64_t kLow = 0x0101010101010101u;
    const std::uint64_t t = (x - kLow) & ~x & (kLow << 7);
    return t ? static_cast<std::size_t>(std::countr_zero(t)) >> 3 : 8;
}

/// The first k ≥ i with v[k] == v[k + 1] (k + 1 < n), or n: where the next run starts.
template <typename T>
std::size_t next_pair(const T* v, std::size_t i, std::size_t n) {
    if constexpr (sizeof(T) == 1) {
        // Eight neighbours at a time: a zero byte of v[i..] ^ v[i+1..] is an equal pair.
        const auto* b = reinterpret_cast<const std::uint8_t*>(v);
        for (; i + 9 <= n; i += 8) {
            const std::size_t z = first_zero_byte(load8(b + i) ^ load8(b + i + 1));
            if (z < 8) return i + z;
        }
    }
    for (; i + 1 < n; ++i)
        if (v[i] == v[i + 1]) return i;
    return n;
}

/// How many values from i equal v[i], at most `max` (and to n).
template <typename T>
std::size_t run_length(const T* v, std::size_t i, std::size_t n, std::size_t max) {
    const std::size_t end = std::min(n, i + max);
    std::size_t j = i + 1;
    if constexpr (sizeof(T) == 1) {
        const auto* b = reinterpret_cast<const std::uint8_t*>(v);
        const std::uint64_t all = 0x0101010101010101u * b[i];
        for (; j + 8 <= end; j += 8) {
            const std::uint64_t x = load8(b + j) ^ all;
            if (x) return j + (static_cast<std::size_t>(std::countr_zero(x)) >> 3) - i;
        }
    }
    while (j < end && v[j] == v[i])
        ++j;
    return j - i;
}

}  // namespace rle_detail

/// plan_rle() of the values v[0 … n−1] compared with ==, the same packets, found faster: the
/// literal stretches are skipped to the next equal pair in one tight loop (eight bytes a step
/// for bytes) instead of value by value. `max_run` is at least 2. tests/output/rle_test.cpp
/// checks it against plan_rle.
template <typename T>
void plan_rle_values(const T* v, std::size_t n, std::size_t max_run, std::size_t max_literal,
                     std::vector<RlePacket>& packets) {
    packets.clear();
    const auto flush_literal = [&](std::size_t from, std::size_t to) {
        push_literals(from, to, max_literal, packets);
    };
    std::size_t literal_start = 0;
    std::size_t i = 0;
    while (i < n) {
        const std::size_t k = rle_detail::next_pair(v, i, n);
        if (k >= n) break;
        const std::size_t r = rle_detail::run_length(v, k, n, max_run);
        flush_literal(literal_start, k);
        packets.push_back({true, k, r});
        i = k + r;
        literal_start = i;
    }
    flush_literal(literal_start, n);
}

/// Runs `encode(i, out)` for items 0 … n−1 (rows, tiles) in parallel, each into its own
/// buffer, and returns the buffers in item order: an item's bytes depend only on the item, so
/// the file is the same whatever the thread count. `encode` returns false to stop (its error
/// is the caller's to report); then the result is empty.
template <typename Encode>
std::vector<std::vector<std::uint8_t>> encode_items(std::size_t n, Encode encode) {
    std::vector<std::vector<std::uint8_t>> out(n);
    std::vector<std::uint8_t> ok(n, 1);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t i = r.begin(); i < r.end(); ++i)
                              ok[i] = encode(i, out[i]) ? 1 : 0;
                      });
    if (std::find(ok.begin(), ok.end(), 0) != ok.end()) out.clear();
    return out;
}

}  // namespace fbtrace::output
