#include "util/sampling.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {

namespace {

/// Kensler's hashed permutation of [0, l): a bijection for every p, walked until it lands inside the range.
uint32_t permute(uint32_t i, uint32_t l, uint32_t p)
{
    uint32_t w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    do {
        i ^= p;
        i *= 0xe170893d;
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i *= 0x0929eb3f;
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i *= 1 | p >> 27;
        i *= 0x6935fa69;
        i ^= (i & w) >> 11;
        i *= 0x74dcb303;
        i ^= (i & w) >> 2;
        i *= 0x9e501cc3;
        i ^= (i & w) >> 2;
        i *= 0xc860a3df;
        i &= w;
        i ^= i >> 5;
    } while (i >= l);
    return (i + p) % l;
}

uint32_t mix(uint32_t h)
{
    // The murmur3 finaliser.
    h ^= h >> 16;
    h *= 0x85ebca6b;
    h ^= h >> 13;
    h *= 0xc2b2ae35;
    h ^= h >> 16;
    return h;
}

}  // namespace

uint32_t hashPixel(int x, int y, uint32_t seed, uint32_t stream)
{
    uint32_t h = mix(uint32_t(x) * 0x9e3779b9u + 0x7f4a7c15u);
    h = mix(h ^ (uint32_t(y) * 0x85ebca77u));
    h = mix(h ^ (seed * 0xc2b2ae3du));
    return mix(h ^ (stream * 0x27d4eb2fu));
}

double uniform01(uint32_t i, uint32_t p)
{
    i ^= p;
    i ^= i >> 17;
    i ^= i >> 10;
    i *= 0xb36534e5;
    i ^= i >> 12;
    i ^= i >> 21;
    i *= 0x93fc4795;
    i ^= 0xdf6e307f;
    i ^= i >> 17;
    i *= 1 | p >> 18;
    return i * (1.0 / 4294967296.0);
}

Imath::V2d correlatedMultiJitter(int s, int n, uint32_t p)
{
    const int m = std::max(1, int(std::sqrt(double(n))));
    const int rows = (n + m - 1) / m;
    const uint32_t k = permute(uint32_t(s), uint32_t(n), p * 0x51633e2d);
    const uint32_t column = k % uint32_t(m), row = k / uint32_t(m);
    const uint32_t sx = permute(column, uint32_t(m), p * 0x68bc21eb);
    const uint32_t sy = permute(row, uint32_t(rows), p * 0x02e5be93);
    const double jx = uniform01(k, p * 0x967a889b);
    const double jy = uniform01(k, p * 0x368cc8b7);
    return {(sx + (sy + jx) / rows) / m, (row + (sx + jy) / m) / rows};
}

Imath::V2d jitteredGrid(int i, int n, uint32_t p)
{
    if (n == 1)
        return {0.5, 0.5};
    return {(i % n + uniform01(uint32_t(2 * i), p)) / n, (i / n + uniform01(uint32_t(2 * i + 1), p)) / n};
}

Imath::V2d concentricDisc(const Imath::V2d& u)
{
    const double a = 2.0 * u.x - 1.0, b = 2.0 * u.y - 1.0;
    if (a == 0.0 && b == 0.0)
        return {0.0, 0.0};
    const double quarter = 0.25 * M_PI;
    if (std::abs(a) > std::abs(b))
        return {a * std::cos(quarter * b / a), a * std::sin(quarter * b / a)};
    return {b * std::cos(2.0 * quarter - quarter * a / b), b * std::sin(2.0 * quarter - quarter * a / b)};
}

}  // namespace focus::detail
