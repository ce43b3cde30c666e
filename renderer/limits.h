// Limits: how much one run may ask for — memory for a frame, sample level, include and
// instgroup nesting, polygon size, OBJ size — checked before anything is allocated, so that a
// scene cannot make fbtrace take more than its own size justifies (docs/security.md).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace fbtrace::render {

/// The sparsest sample level: one sample per 256 x 256 pixels (scene and --samples alike).
inline constexpr int kMinSampleLevel = -8;
/// The widest pixel filter, in pixels (scene and --filter alike): its weights and the border
/// of samples each tile takes grow with it, and past 2^31 its halo would not fit an int.
inline constexpr float kMaxFilterWidth = 256;

struct Limits {
    /// Bytes a frame's buffers and sample blocks may take, and where the figure comes from
    /// ("physical memory", "the cgroup's memory.max", "--max-memory", "the --safe limit").
    /// Default-constructed limits (library callers, tests) bound nothing but the depths.
    std::uint64_t memory = UINT64_MAX;
    std::string memory_source;
    /// The highest `samples` level a scene may ask for (4^level samples per pixel).
    int max_sample_level = 8;
    int max_include_depth = 32;
    /// Instgroups on one path of the instance tree, the root's included.
    int max_instgroup_depth = 64;
    /// Vertices of one polygon, its holes' included.
    std::uint64_t max_polygon_vertices = 1000000;
    /// Bytes of one OBJ file: the memory limit when not lowered.
    std::uint64_t max_obj_bytes = UINT64_MAX;
    /// Whether --safe lowered the figures (messages say how to raise a limit).
    bool safe = false;

    /// Instances one frame's tree may place: an instance costs about 1 KiB (its matrices,
    /// materials and Embree's copy), so a tiny scene of nested instgroups that multiply cannot
    /// flatten into more than the memory limit holds.
    std::uint64_t max_instances() const { return memory / 1024; }

    /// The limits of a run: generous by default, modest with --safe; `max_memory` (the
    /// operator's --max-memory) replaces the memory figure either way.
    static Limits for_run(bool safe, std::optional<std::uint64_t> max_memory);
    /// For messages: " (--safe lowered it from NORMAL)" under --safe, else "".
    std::string lowered(const std::string& normal) const;
};

/// The memory this process may use: physical memory, or the cgroup's memory.max when lower;
/// `source` says which.
std::uint64_t available_memory(std::string& source);

/// Bytes in readable binary units: "512 B", "3.5 KiB", "68.7 GiB".
std::string readable_bytes(std::uint64_t bytes);

/// "512", "512K", "2G", "1.5T" (binary suffixes, case-insensitive) as bytes; nullopt if not.
std::optional<std::uint64_t> parse_size(const std::string& text);

}  // namespace fbtrace::render
