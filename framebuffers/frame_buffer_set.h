// FrameBufferSet: the resolved per-pixel buffers of a render, one plane per (buffer, mode).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "framebuffers/plan.h"
#include "framebuffers/zeroed_storage.h"

namespace fbtrace::fb {

/// One resolved buffer. Canonical storage is float32, or uint32 for labels; components are
/// interleaved; row 0 is the bottom row.
struct Plane {
    BufferId buffer = BufferId::kRgba;
    Interp mode = Interp::kInterpolate;
    int components = 0;
    bool integer = false;
    Precision precision = Precision::k8;
    ZeroedStorage<float> values;          // !integer (sized once: see zeroed_storage.h)
    ZeroedStorage<std::uint32_t> labels;  // integer

    std::size_t index(int width, int x, int y) const {
        return (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                static_cast<std::size_t>(x)) *
               static_cast<std::size_t>(components);
    }
};

/// Every planned plane of a frame, allocated from the plan and nothing more.
class FrameBufferSet {
  public:
    FrameBufferSet() = default;
    FrameBufferSet(const Plan& plan, int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }

    /// The plane of `b` resolved in `mode`, or nullptr if the plan has none.
    Plane* find(BufferId b, Interp mode);
    const Plane* find(BufferId b, Interp mode) const;

    std::vector<Plane>& planes() { return planes_; }
    const std::vector<Plane>& planes() const { return planes_; }

    /// Bytes held by all planes (memory tests and benchmarks).
    std::size_t bytes() const;
    /// Bytes the planes of `plan` take at `width` x `height`, computed without allocating
    /// (the memory check before a frame); `planes` gets their count.
    static std::uint64_t planned_bytes(const Plan& plan, int width, int height,
                                       std::size_t* planes = nullptr);

  private:
    /// The planes of `plan`, described but empty.
    static std::vector<Plane> planned_planes(const Plan& plan);

    int width_ = 0;
    int height_ = 0;
    std::vector<Plane> planes_;
};

}  // namespace fbtrace::fb
