// Deterministic sample patterns for the renderer: every pixel draws from its own stream, named by a hash of
// its coordinates and the seed, so a render does not depend on how its pixels are shared among threads.
#pragma once
#include <cstdint>

#include <Imath/ImathVec.h>

namespace focus::detail {

/// A well-mixed 32-bit hash of three words and a stream number: a pixel's pattern for one dimension.
uint32_t hashPixel(int x, int y, uint32_t seed, uint32_t stream);

/// A number in [0, 1) from index i of pattern p (Kensler 2013, "Correlated Multi-Jittered Sampling", randfloat).
double uniform01(uint32_t i, uint32_t p);

/// Sample s of the n-sample correlated multi-jittered pattern p in [0, 1)² (Kensler 2013): stratified in 2D and
/// along each axis, so noise in edges and gradients falls faster than with independent samples.
Imath::V2d correlatedMultiJitter(int s, int n, uint32_t p);

/// The centre of stratum i of an n×n grid over [0, 1)², jittered within the stratum by pattern p; for n = 1 the
/// square's centre, unjittered.
Imath::V2d jitteredGrid(int i, int n, uint32_t p);

/// Shirley & Chiu's concentric map of [0, 1)² onto the unit disc: uniform in area and keeps strata compact.
Imath::V2d concentricDisc(const Imath::V2d& u);

}  // namespace focus::detail
