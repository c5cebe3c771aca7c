#include "render/solid_texture.h"

#include <cmath>
#include <cstdint>

namespace focus::detail {

namespace {

/// A value in [0, 1) at an integer lattice point.
double latticeValue(int64_t x, int64_t y, int64_t z)
{
    uint64_t h = uint64_t(x) * 0x9e3779b97f4a7c15ull ^ uint64_t(y) * 0xc2b2ae3d27d4eb4full
                 ^ uint64_t(z) * 0x165667b19e3779f9ull;
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    return double(h >> 11) * (1.0 / 9007199254740992.0);
}

/// Perlin's quintic fade: the interpolated noise has continuous first and second derivatives.
double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }

double valueNoise(const Imath::V3d& p)
{
    const double fx = std::floor(p.x), fy = std::floor(p.y), fz = std::floor(p.z);
    const int64_t x = int64_t(fx), y = int64_t(fy), z = int64_t(fz);
    const double u = fade(p.x - fx), v = fade(p.y - fy), w = fade(p.z - fz);
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    auto edge = [&](int64_t dy, int64_t dz) {
        return lerp(latticeValue(x, y + dy, z + dz), latticeValue(x + 1, y + dy, z + dz), u);
    };
    return lerp(lerp(edge(0, 0), edge(1, 0), v), lerp(edge(0, 1), edge(1, 1), v), w);
}

double fractalNoise(const Imath::V3d& p, int octaves)
{
    double sum = 0.0, weight = 1.0, total = 0.0, frequency = 1.0;
    for (int o = 0; o < octaves; ++o) {
        sum += weight * valueNoise(p * frequency);
        total += weight;
        weight *= 0.5;
        frequency *= 2.0;
    }
    return sum / total;
}

double checker(const Imath::V3d& p)
{
    const int64_t parity = int64_t(std::floor(p.x + 0.5)) + int64_t(std::floor(p.y + 0.5))
                           + int64_t(std::floor(p.z + 0.5));
    return double(parity & 1);
}

}  // namespace

Imath::C3f evaluateTexture(const SceneTexture& texture, const Imath::V3d& local)
{
    const Imath::V3d p = local / texture.scale;
    double t = 0.0;
    switch (texture.kind) {
    case SceneTexture::Kind::Constant: return texture.colourA;
    case SceneTexture::Kind::Checker: t = checker(p); break;
    case SceneTexture::Kind::Noise: t = fractalNoise(p, texture.octaves); break;
    }
    return texture.colourA + (texture.colourB - texture.colourA) * float(t);
}

}  // namespace focus::detail
