// FrameBufferSet: the resolved per-pixel buffers of a render, one plane per (buffer, mode).
#include "framebuffers/frame_buffer_set.h"

namespace fbtrace::fb {

FrameBufferSet::FrameBufferSet(const Plan& plan, int width, int height)
    : width_(width), height_(height) {
    const std::size_t pixels = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    for (int b = 0; b < kBufferCount; ++b) {
        const BufferPlan& bp = plan.buffers[b];
        for (int m = 0; m < 2; ++m) {
            if (!bp.modes[m]) continue;
            // Coverage has a single meaning; keep one plane for it.
            if (static_cast<BufferId>(b) == BufferId::kCoverage && m == 1 && bp.modes[0]) continue;
            Plane p;
            p.buffer = static_cast<BufferId>(b);
            p.mode = static_cast<Interp>(m);
            p.components = bp.components;
            p.integer = bp.integer;
            p.precision = bp.precision;
            // Zero pages, first touched by the tiles that write them (zeroed_storage.h).
            if (p.integer)
                p.u.resize(pixels * static_cast<std::size_t>(p.components));
            else
                p.f.resize(pixels * static_cast<std::size_t>(p.components));
            planes_.push_back(std::move(p));
        }
    }
}

Plane* FrameBufferSet::find(BufferId b, Interp mode) {
    for (Plane& p : planes_)
        if (p.buffer == b && (p.mode == mode || b == BufferId::kCoverage)) return &p;
    return nullptr;
}

const Plane* FrameBufferSet::find(BufferId b, Interp mode) const {
    return const_cast<FrameBufferSet*>(this)->find(b, mode);
}

std::size_t FrameBufferSet::bytes() const {
    std::size_t n = 0;
    for (const Plane& p : planes_)
        n += p.f.size() * sizeof(float) + p.u.size() * sizeof(std::uint32_t);
    return n;
}

}  // namespace fbtrace::fb
