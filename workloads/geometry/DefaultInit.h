// An allocator whose value-less construct() default-initialises: a
// std::vector<uint32_t, DefaultInitAllocator<uint32_t>> of n elements is not zero-filled
// first, for buffers that are written in full anyway (the 512 MiB GrUG hash table).
// Big buffers are asked for in transparent huge pages (Linux MADV_HUGEPAGE), which makes
// their first touch ~500x fewer page faults; where the kernel says no, nothing changes.
#pragma once

#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

namespace grug {

void adviseHuge(void* p, size_t bytes); // madvise(MADV_HUGEPAGE); failures are ignored

template <typename T> struct DefaultInitAllocator : std::allocator<T> {
    template <typename U> struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <typename U> DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
    template <typename U> bool operator==(const DefaultInitAllocator<U>&) const noexcept { return true; }
    template <typename U> bool operator!=(const DefaultInitAllocator<U>&) const noexcept { return false; }
    static constexpr size_t kHugeBytes = size_t(32) << 20; // from here on: huge pages
    static constexpr size_t kHugePage = size_t(2) << 20;

    T* allocate(size_t n)
    {
        const size_t bytes = n * sizeof(T);
        if (bytes < kHugeBytes) return std::allocator<T>::allocate(n);
        void* p = std::aligned_alloc(kHugePage, (bytes + kHugePage - 1) / kHugePage * kHugePage);
        if (!p) throw std::bad_alloc();
        adviseHuge(p, bytes);
        return static_cast<T*>(p);
    }
    void deallocate(T* p, size_t n)
    {
        if (n * sizeof(T) < kHugeBytes)
            std::allocator<T>::deallocate(p, n);
        else
            std::free(p);
    }

    template <typename U> void construct(U* p) noexcept(std::is_nothrow_default_constructible<U>::value)
    {
        ::new (static_cast<void*>(p)) U;
    }
    template <typename U, typename... Args> void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

} // namespace grug
