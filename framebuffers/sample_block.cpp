// SampleBlock: the samples of one tile (and its borders), holding only planned channels.
#include "framebuffers/sample_block.h"

#include <algorithm>

namespace fbtrace::fb {

void SampleBlock::configure(const SampleChannels& channels, const Plan& plan) {
    channels_ = channels;
    choose_columns(plan);
    size_ = 0;
    capacity_ = 0;
    grow(1024);
}

void SampleBlock::choose_columns(const Plan& plan) {
    const SampleChannels& channels = channels_;
    for (const BufferKind& kind : kBufferKinds) {
        const int b = index_of(kind.id);
        const bool column = kind.sampled && channels.wants(kind.id);
        // Cryptomatte layers: one uint32 id per sample, ranked into float pairs per pixel.
        labels_of_[b] =
            column && (buffer_is_integer(kind.id, plan.user) || kind.element == Element::kRanks);
        // A label column holds one uint32 per sample whatever the type's component count.
        components_[b] = !column ? 0 : labels_of_[b] ? 1 : buffer_components(kind.id, plan.user);
    }
}

void SampleBlock::grow(std::size_t n) {
    capacity_ = n;
    x_.resize(n);
    y_.resize(n);
    if (channels_.kept) time_.resize(n);
    for (int b = 0; b < kBufferCount; ++b) {
        if (components_[b] == 0) continue;
        if (labels_of_[b])
            labels_[b].resize(n);
        else
            values_[b].resize(static_cast<std::size_t>(components_[b]) * n);
    }
}

std::size_t SampleBlock::bytes_per_sample(const SampleChannels& channels, const Plan& plan) {
    SampleBlock shape;  // columns chosen, nothing reserved
    shape.channels_ = channels;
    shape.choose_columns(plan);
    std::size_t bytes = (channels.kept ? 3 : 2) * sizeof(float);  // x, y (and time)
    for (int b = 0; b < kBufferCount; ++b)
        bytes += static_cast<std::size_t>(shape.components_[b]) * 4;  // float or uint32
    return bytes;
}

std::size_t SampleBlock::capacity_bytes() const {
    std::size_t bytes = (x_.capacity() + y_.capacity() + time_.capacity()) * sizeof(float);
    for (int b = 0; b < kBufferCount; ++b)
        bytes +=
            values_[b].capacity() * sizeof(float) + labels_[b].capacity() * sizeof(std::uint32_t);
    return bytes;
}

}  // namespace fbtrace::fb
