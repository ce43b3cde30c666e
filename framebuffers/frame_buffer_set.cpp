// FrameBufferSet: the resolved per-pixel buffers of a render, one plane per (buffer, mode).
#include "framebuffers/frame_buffer_set.h"

#include <algorithm>

namespace fbtrace::fb {

std::vector<Plane> FrameBufferSet::planned_planes(const Plan& plan) {
    std::vector<Plane> planes;
    for (int b = 0; b < kBufferCount; ++b) {
        const BufferPlan& wanted = plan.buffers[b];
        for (int mode = 0; mode < 2; ++mode) {
            if (!wanted.modes[mode]) continue;
            // One meaning in both modes (coverage): one plane.
            if (one_plane_for_both_modes(static_cast<BufferId>(b)) && mode == 1 && wanted.modes[0])
                continue;
            Plane& plane = planes.emplace_back();
            plane.buffer = static_cast<BufferId>(b);
            plane.mode = static_cast<Interp>(mode);
            plane.components = wanted.components;
            plane.integer = wanted.integer;
            plane.precision = wanted.precision;
        }
    }
    return planes;
}

std::uint64_t FrameBufferSet::planned_bytes(const Plan& plan, int width, int height,
                                            std::size_t* planes) {
    const std::vector<Plane> planned = planned_planes(plan);
    if (planes) *planes = planned.size();
    std::uint64_t per_pixel = 0;
    for (const Plane& p : planned)  // float32 or uint32 per component, whatever the precision
        per_pixel += static_cast<std::uint64_t>(p.components) * 4;
    return per_pixel * static_cast<std::uint64_t>(std::max(width, 0)) *
           static_cast<std::uint64_t>(std::max(height, 0));
}

FrameBufferSet::FrameBufferSet(const Plan& plan, int width, int height)
    : width_(width), height_(height), planes_(planned_planes(plan)) {
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    for (Plane& plane : planes_) {
        // Zero pages, first touched by the tiles that write them (zeroed_storage.h).
        if (plane.integer)
            plane.labels.resize(pixels * static_cast<std::size_t>(plane.components));
        else
            plane.values.resize(pixels * static_cast<std::size_t>(plane.components));
    }
}

Plane* FrameBufferSet::find(BufferId b, Interp mode) {
    for (Plane& p : planes_)
        if (p.buffer == b && (p.mode == mode || one_plane_for_both_modes(b))) return &p;
    return nullptr;
}

const Plane* FrameBufferSet::find(BufferId b, Interp mode) const {
    return const_cast<FrameBufferSet*>(this)->find(b, mode);
}

std::size_t FrameBufferSet::bytes() const {
    std::size_t total = 0;
    for (const Plane& p : planes_)
        total += p.values.size() * sizeof(float) + p.labels.size() * sizeof(std::uint32_t);
    return total;
}

}  // namespace fbtrace::fb
