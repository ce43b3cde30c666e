// Run-length planning shared by the hand-written RLE writers (RLA, SGI, Softimage PIC, Alias
// PIX, Maya IFF): where runs and literal stretches go. Each format spells the packets its own way.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace fbtrace::output {

/// `length` values from `start`: one value repeated (a run) or values copied as they are.
struct RlePacket {
    bool run;
    std::size_t start;
    std::size_t length;
};

/// Splits values 0 … n−1 into packets. Every stretch of two or more equal values becomes runs
/// of at most `max_run` (a remainder of one value joins the literal that follows); everything
/// else goes into literals of at most `max_literal`. `equal(i, j)` compares values i and j.
template <typename Equal>
void plan_rle(std::size_t n, std::size_t max_run, std::size_t max_literal, Equal equal,
              std::vector<RlePacket>& packets) {
    packets.clear();
    const auto flush_literal = [&](std::size_t from, std::size_t to) {
        for (std::size_t at = from; at < to; at += max_literal)
            packets.push_back({false, at, std::min(max_literal, to - at)});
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

}  // namespace fbtrace::output
