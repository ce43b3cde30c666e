// SampleBlock: the samples of one tile (and its borders), holding only planned channels.
#include "framebuffers/sample_block.h"

#include <algorithm>

namespace fbtrace::fb {

void SampleBlock::configure(const SampleChannels& channels, const Plan& plan) {
    channels_ = channels;
    for (int b = 0; b < kUserBufferCount; ++b) {
        const BufferId id = user_buffer(b);
        user_components_[b] = channels.user[b] ? buffer_components(id, plan.user) : 0;
        user_integer_[b] = channels.user[b] && buffer_is_integer(id, plan.user);
        if (user_integer_[b]) user_components_[b] = 1;
    }
    size_ = 0;
    capacity_ = 0;
    grow(1024);
}

void SampleBlock::grow(std::size_t n) {
    capacity_ = n;
    x_.resize(n);
    y_.resize(n);
    rgba_.resize(4 * n);
    if (channels_.z) z_.resize(n);
    if (channels_.n) n_.resize(3 * n);
    if (channels_.m) m_.resize(3 * n);
    if (channels_.tag) tag_.resize(n);
    for (int b = 0; b < kUserBufferCount; ++b) {
        if (!channels_.user[b]) continue;
        if (user_integer_[b])
            user_u_[b].resize(n);
        else
            user_f_[b].resize(static_cast<std::size_t>(user_components_[b]) * n);
    }
}

std::size_t SampleBlock::capacity_bytes() const {
    std::size_t bytes = (x_.capacity() + y_.capacity() + rgba_.capacity() + z_.capacity() +
                         n_.capacity() + m_.capacity()) *
                            sizeof(float) +
                        tag_.capacity() * sizeof(std::uint32_t);
    for (int b = 0; b < kUserBufferCount; ++b)
        bytes +=
            user_f_[b].capacity() * sizeof(float) + user_u_[b].capacity() * sizeof(std::uint32_t);
    return bytes;
}

}  // namespace fbtrace::fb
