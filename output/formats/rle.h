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

/// The first k ≥ i with v[k] == v[k + 1] (k + 1 < n), or n: where the next run starts (wider
/// values; bytes go through equal_pairs).
template <typename T>
std::size_t next_pair(const T* v, std::size_t i, std::size_t n) {
    for (; i + 1 < n; ++i)
        if (v[i] == v[i + 1]) return i;
    return n;
}

/// How many values from i equal v[i], at most `max` (and to n).
template <typename T>
std::size_t run_length(const T* v, std::size_t i, std::size_t n, std::size_t max) {
    const std::size_t end = std::min(n, i + max);
    std::size_t j = i + 1;
    while (j < end && v[j] == v[i])
        ++j;
    return j - i;
}

/// Bit k of `bits` (word k / 64, bit k % 64) set where b[k] == b[k + 1], for k < n − 1; the
/// other bits clear. Eight neighbours a step: the zero bytes of b[k..] ^ b[k+1..], each
/// byte's top bit gathered into one byte by a multiply.
inline void equal_pairs(const std::uint8_t* b, std::size_t n, std::vector<std::uint64_t>& bits) {
    bits.assign((n + 63) / 64, 0);
    constexpr std::uint64_t kLow7 = 0x7f7f7f7f7f7f7f7fu;
    std::size_t k = 0;
    for (; k + 9 <= n; k += 8) {
        const std::uint64_t x = load8(b + k) ^ load8(b + k + 1);
        const std::uint64_t zero = ~(((x & kLow7) + kLow7) | x | kLow7);  // top bit: byte 0
        const std::uint64_t byte = ((zero >> 7) * 0x0102040810204080u) >> 56;
        bits[k / 64] |= byte << (k % 64);
    }
    for (; k + 1 < n; ++k)
        if (b[k] == b[k + 1]) bits[k / 64] |= std::uint64_t{1} << (k % 64);
}

/// The first set bit at or after `i` in `bits`, or `none`.
inline std::size_t next_set(const std::vector<std::uint64_t>& bits, std::size_t i,
                            std::size_t none) {
    std::size_t w = i / 64;
    if (w >= bits.size()) return none;
    std::uint64_t word = bits[w] & (~std::uint64_t{0} << (i % 64));
    while (word == 0) {
        if (++w == bits.size()) return none;
        word = bits[w];
    }
    return w * 64 + static_cast<std::size_t>(std::countr_zero(word));
}

/// How many bits from `i` on are set in a row, at most `max`.
inline std::size_t ones_from(const std::vector<std::uint64_t>& bits, std::size_t i,
                             std::size_t max) {
    std::size_t count = 0;
    while (count < max && i / 64 < bits.size()) {
        const std::size_t shift = i % 64;
        const auto ones = static_cast<std::size_t>(std::countr_one(bits[i / 64] >> shift));
        count += ones;
        if (ones < 64 - shift) break;
        i += ones;
    }
    return std::min(count, max);
}

}  // namespace rle_detail

/// The packets of plan_rle() for the values v[0 … n−1] compared with ==, handed to
/// `packet(const RlePacket&)` in order instead of stored, found faster: the literal stretches
/// are skipped to the next equal pair in one tight loop instead of value by value (for bytes,
/// through a bit mask of every equal pair, built eight bytes a step). `max_run` is at least 2.
/// tests/output/rle_test.cpp checks it against plan_rle.
template <typename T, typename Packet>
void for_each_rle_packet(const T* v, std::size_t n, std::size_t max_run, std::size_t max_literal,
                         Packet&& packet) {
    const auto flush_literal = [&](std::size_t from, std::size_t to) {
        for (std::size_t at = from; at < to; at += max_literal)
            packet(RlePacket{false, at, std::min(max_literal, to - at)});
    };
    std::size_t literal_start = 0;
    std::size_t i = 0;
    if constexpr (sizeof(T) == 1) {
        // Bytes: the equal neighbours of the whole stretch as bits first; a run starts at the
        // next set bit and lasts one value more than the set bits in a row from there.
        thread_local std::vector<std::uint64_t> pairs;
        rle_detail::equal_pairs(reinterpret_cast<const std::uint8_t*>(v), n, pairs);
        while (i < n) {
            const std::size_t k = rle_detail::next_set(pairs, i, n);
            if (k >= n) break;
            const std::size_t r = 1 + rle_detail::ones_from(pairs, k, max_run - 1);
            flush_literal(literal_start, k);
            packet(RlePacket{true, k, r});
            i = k + r;
            literal_start = i;
        }
    } else {
        while (i < n) {
            const std::size_t k = rle_detail::next_pair(v, i, n);
            if (k >= n) break;
            const std::size_t r = rle_detail::run_length(v, k, n, max_run);
            flush_literal(literal_start, k);
            packet(RlePacket{true, k, r});
            i = k + r;
            literal_start = i;
        }
    }
    flush_literal(literal_start, n);
}

/// for_each_rle_packet()'s packets in `packets` (cleared first).
template <typename T>
void plan_rle_values(const T* v, std::size_t n, std::size_t max_run, std::size_t max_literal,
                     std::vector<RlePacket>& packets) {
    packets.clear();
    for_each_rle_packet(v, n, max_run, max_literal,
                        [&](const RlePacket& p) { packets.push_back(p); });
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
