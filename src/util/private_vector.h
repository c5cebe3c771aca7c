// Scratch vectors written in the hot loops that run on several threads.
#pragma once
#include <cstddef>
#include <new>
#include <vector>

namespace focus::detail {

/// Allocates whole cache lines, aligned, so that a block shares no line with any other. Small heap blocks sit
/// side by side: scratch the calling thread allocates while a parallel loop runs can land beside data allocated
/// before it that every thread reads for every sample (a GroupLayout's vectors), and then each write to the
/// scratch moves that line from the other core (false sharing: the spread took twice the CPU time on two
/// threads as on one).
template <class T>
struct CacheLineAllocator {
    using value_type = T;
    static constexpr size_t kLine = 64;

    CacheLineAllocator() = default;
    template <class U>
    CacheLineAllocator(const CacheLineAllocator<U>&) {}

    T* allocate(size_t n) { return static_cast<T*>(::operator new(wholeLines(n), std::align_val_t(kLine))); }
    // Unsized: clang declares the sized aligned delete only with -fsized-deallocation.
    void deallocate(T* p, size_t) { ::operator delete(p, std::align_val_t(kLine)); }

    template <class U>
    bool operator==(const CacheLineAllocator<U>&) const { return true; }
    template <class U>
    bool operator!=(const CacheLineAllocator<U>&) const { return false; }

private:
    static size_t wholeLines(size_t n) { return (n * sizeof(T) + kLine - 1) / kLine * kLine; }
};

/// A vector for one thread's scratch in a parallel loop: written per sample without slowing the other threads.
template <class T>
using PrivateVector = std::vector<T, CacheLineAllocator<T>>;

}  // namespace focus::detail
