// Procedural fog written as OpenVDB files, so the samples and the tests have volumes made by the project's own
// code: a uniform box (a slab whose transmittance is known in closed form) and a noisy puff of smoke.
#pragma once
#include <cstdint>
#include <string>

#include <Imath/ImathVec.h>

namespace focus {

struct FogShape {
    enum class Kind {
        Box,   ///< uniform density inside the box centre ± halfSize, voxel faces on the box's faces
        Puff,  ///< a ball of radius `radius` whose edge is eaten away by value noise
    };
    Kind kind = Kind::Puff;
    Imath::V3d centre{0.0};      ///< world (scene) units
    Imath::V3d halfSize{1.0};    ///< box
    double radius = 1.0;         ///< puff
    double voxelSize = 0.1;      ///< edge of a voxel, world units
    double density = 1.0;        ///< extinction per world unit: the box's; the puff's core's mean (±50% noise)
    uint32_t seed = 0;           ///< puff: shifts the noise, for a different puff of the same size
};

/// Writes `shape` as the float fog-volume grid "density" of the VDB file `path`, its voxels in world
/// coordinates through the grid's transform (scale by the voxel size, then the shape's offset). Deterministic
/// in its voxels. Written as writeImageAtomically writes images (image_io.h): a temporary file beside `path`,
/// every write checked, synced and read back, then renamed over it. False with a one-line *error for a
/// non-positive size or density, more than 64 million voxels, or a file it cannot write.
bool writeFogShape(const std::string& path, const FogShape& shape, std::string* error);

}  // namespace focus
