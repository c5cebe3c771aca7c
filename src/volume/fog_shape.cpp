// The fog shapes' densities; src/volume/vdb/ voxelizes and writes them.
#include "focus/fog_shape.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/strutil.h>

#include "render/solid_texture.h"
#include "volume/vdb/fog_grids.h"

namespace focus {

namespace {

double smoothstep(double edge0, double edge1, double x)
{
    const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

/// Fractal value noise in about [0, 1] with features a third of the puff's radius; the seed moves the puff
/// through the noise.
double puffNoise(const FogShape& shape, const Imath::V3d& p)
{
    SceneTexture noise;
    noise.kind = SceneTexture::Kind::Noise;
    noise.colourB = Imath::C3f(1.0f);
    noise.scale = shape.radius / 3.0;
    noise.octaves = 4;
    const Imath::V3d offset = Imath::V3d(12.9898, 78.233, 37.719) * double(shape.seed);
    return detail::evaluateTexture(noise, p - shape.centre + offset * noise.scale).x;
}

/// Noise eats up to 40% of the radius from the edge inwards, then the density fades in over 30% of it; inside,
/// noise varies the density by ±50% about shape.density. Zero at and beyond the radius.
double puffDensity(const FogShape& shape, const Imath::V3d& p)
{
    const double n = puffNoise(shape, p);
    const double inside = 1.0 - (p - shape.centre).length() / shape.radius - 0.4 * n;
    return shape.density * smoothstep(0.0, 0.3, inside) * (0.5 + n);
}

}  // namespace

bool writeFogShape(const std::string& path, const FogShape& shape, std::string* error)
{
    const bool box = shape.kind == FogShape::Kind::Box;
    const Imath::V3d halfSize = box ? shape.halfSize : Imath::V3d(shape.radius);
    if (!(shape.voxelSize > 0.0) || !(halfSize.x > 0.0 && halfSize.y > 0.0 && halfSize.z > 0.0)
        || !(shape.density > 0.0)) {
        *error = "the fog's voxel size, extent and density must be positive";
        return false;
    }
    // Whole voxels: the box's faces snap to the voxel grid about its centre.
    const Imath::V3i count(int(std::max(1.0, std::round(2.0 * halfSize.x / shape.voxelSize))),
                           int(std::max(1.0, std::round(2.0 * halfSize.y / shape.voxelSize))),
                           int(std::max(1.0, std::round(2.0 * halfSize.z / shape.voxelSize))));
    if (double(count.x) * count.y * count.z > 64e6) {
        *error = OIIO::Strutil::fmt::format("{}x{}x{} voxels is too many (at most 64 million)", count.x, count.y,
                                            count.z);
        return false;
    }
    const Imath::V3d corner = shape.centre - Imath::V3d(count) * (0.5 * shape.voxelSize);
    return detail::writeFogGrid(path, "density", corner, count, shape.voxelSize, [&](const Imath::V3d& p) {
        return float(box ? shape.density : puffDensity(shape, p));
    }, error);
}

}  // namespace focus
