// Vectors whose resize leaves the new elements for their first writer.
#pragma once
#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace focus::detail {

/// An allocator whose construct() without arguments default-initialises, leaving a number or a plain struct as it
/// is: resize() then only reserves the pages, and the parallel pass that writes every element touches them first.
/// Value-initialising them instead faults a frame's arrays in on the one resizing thread, while the other waits
/// (a fresh page costs microseconds on a virtual machine: 256 MiB took a second to touch here).
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };

    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

    template <class U>
    void construct(U* p) noexcept
    {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

/// For arrays whose every element a later pass writes before any is read.
template <class T>
using UninitialisedVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace focus::detail
