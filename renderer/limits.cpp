// Limits: the defaults, the memory the machine offers, and sizes in readable units.
#include "renderer/limits.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string_view>

namespace fbtrace::render {
namespace {

// The --safe figures (docs/security.md): enough for every scene of this repository and for
// production frames of 8K with every buffer, little enough for a shared machine.
constexpr std::uint64_t kSafeMemory = std::uint64_t(2) << 30;
constexpr int kSafeSampleLevel = 4;  // 256 samples per pixel: the speed-vs-error reference
constexpr int kSafeIncludeDepth = 8;
constexpr int kSafeInstgroupDepth = 16;
constexpr std::uint64_t kSafePolygonVertices = 10000;
constexpr std::uint64_t kSafeObjBytes = std::uint64_t(256) << 20;

// The cgroup v2 limit of this process ("max" or absent: none).
std::optional<std::uint64_t> cgroup_memory_max() {
    std::ifstream in("/sys/fs/cgroup/memory.max");
    std::string word;
    if (!(in >> word) || word == "max") return std::nullopt;
    return parse_size(word);
}

}  // namespace

std::uint64_t available_memory(std::string& source) {
    const long pages = sysconf(_SC_PHYS_PAGES);
    const long page = sysconf(_SC_PAGE_SIZE);
    std::uint64_t bytes =
        pages > 0 && page > 0 ? std::uint64_t(pages) * std::uint64_t(page) : std::uint64_t(4) << 30;
    source = "physical memory";
    if (const std::optional<std::uint64_t> cg = cgroup_memory_max(); cg && *cg < bytes) {
        bytes = *cg;
        source = "the cgroup's memory.max";
    }
    return bytes;
}

Limits Limits::for_run(bool safe, std::optional<std::uint64_t> max_memory) {
    Limits l;
    l.memory = available_memory(l.memory_source);
    l.safe = safe;
    if (safe) {
        if (kSafeMemory < l.memory) {
            l.memory = kSafeMemory;
            l.memory_source = "the --safe limit";
        }
        l.max_sample_level = kSafeSampleLevel;
        l.max_include_depth = kSafeIncludeDepth;
        l.max_instgroup_depth = kSafeInstgroupDepth;
        l.max_polygon_vertices = kSafePolygonVertices;
    }
    if (max_memory) {
        l.memory = *max_memory;
        l.memory_source = "--max-memory";
    }
    l.max_obj_bytes = safe ? std::min(kSafeObjBytes, l.memory) : l.memory;
    return l;
}

std::string Limits::lowered(const std::string& normal) const {
    return safe ? " (--safe lowered it from " + normal + ")" : "";
}

std::string readable_bytes(std::uint64_t bytes) {
    static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    double v = static_cast<double>(bytes);
    int unit = 0;
    while (v >= 1024 && unit < 6) {
        v /= 1024;
        ++unit;
    }
    char text[32];
    if (unit == 0)
        std::snprintf(text, sizeof text, "%llu B", static_cast<unsigned long long>(bytes));
    else
        std::snprintf(text, sizeof text, "%.1f %s", v, kUnits[unit]);
    return text;
}

std::optional<std::uint64_t> parse_size(const std::string& text) {
    std::size_t digits = 0;
    while (digits < text.size() &&
           (std::isdigit(static_cast<unsigned char>(text[digits])) || text[digits] == '.'))
        ++digits;
    if (digits == 0 || digits + 1 < text.size()) return std::nullopt;
    char* end = nullptr;
    const std::string number = text.substr(0, digits);
    const double value = std::strtod(number.c_str(), &end);
    if (end != number.c_str() + number.size()) return std::nullopt;
    int shift = 0;
    if (digits < text.size()) {
        static constexpr std::string_view kSuffixes = "KMGTP";
        const std::size_t at = kSuffixes.find(static_cast<char>(std::toupper(text[digits])));
        if (at == std::string_view::npos) return std::nullopt;
        shift = 10 * static_cast<int>(at + 1);
    }
    const double bytes = std::ldexp(value, shift);
    if (!(bytes >= 1) || bytes >= 0x1p63) return std::nullopt;
    return static_cast<std::uint64_t>(bytes);
}

}  // namespace fbtrace::render
