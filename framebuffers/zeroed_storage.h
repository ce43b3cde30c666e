// ZeroedStorage<T>: the storage of a frame-buffer plane, a std::vector whose allocator takes
// zeroed memory from calloc and does not write it again when the vector is sized. A large plane
// then comes from fresh zero pages that the render's tiles fault in, in parallel, where they
// first write; nothing zero-fills the whole frame on one thread before the render.
//
// The allocator makes value-initialisation (resize(n), vector(n)) a no-op, which is right only
// for memory that has held no element since calloc returned it. Plane storage is sized once, at
// construction; do not shrink and regrow it (resize(smaller) then resize(larger) would keep the
// old values instead of zeros). Construction from a value (assign(n, v), push_back(v)) and
// copies store as usual.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace fbtrace::fb {

template <class T>
struct ZeroedAllocator {
    static_assert(std::is_trivial_v<T>, "zero bytes must be a valid T");
    using value_type = T;

    ZeroedAllocator() noexcept = default;
    template <class U>
    ZeroedAllocator(const ZeroedAllocator<U>&) noexcept {}

    T* allocate(std::size_t n) {
        if (void* p = std::calloc(n, sizeof(T))) return static_cast<T*>(p);
        throw std::bad_alloc();
    }
    void deallocate(T* p, std::size_t) noexcept { std::free(p); }

    /// Value-initialisation: calloc's memory is already zero.
    template <class U>
    void construct(U*) noexcept {}
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    template <class U>
    bool operator==(const ZeroedAllocator<U>&) const noexcept {
        return true;
    }
};

template <class T>
using ZeroedStorage = std::vector<T, ZeroedAllocator<T>>;

}  // namespace fbtrace::fb
