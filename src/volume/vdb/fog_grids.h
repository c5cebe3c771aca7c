// The OpenVDB side of volume.h behind an OpenVDB-free interface: fog_grids.cpp is the one translation unit
// that includes OpenVDB's headers (they dominate build time); the marching, shading and deep samples live in
// ordinary files and reach the grids only through FogProbe.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Imath/ImathColor.h>
#include <Imath/ImathVec.h>

#include "focus/volume.h"

namespace focus::detail {

/// What the fog holds at one point, with the render's scales applied.
struct FogPoint {
    double extinction = 0.0;           ///< σt, per scene unit
    double emission = 0.0;             ///< emitted radiance per scene unit of path
    Imath::C3f albedo{1.0f};           ///< σs/σt
    double lightTransmittance = 1.0;   ///< of the way to the light; 1 before cacheLightTransmittance
};

/// A stretch [begin, end) of a ray, in world distance along its unit direction.
struct RaySpan {
    double begin = 0.0;
    double end = 0.0;
};

class FogProbe;

/// A volume's grids as one render reads them: its options' scales, an acceleration structure of the density's
/// active voxels and, once cached, the transmittance towards the light. Shared read-only by the threads.
class FogField {
public:
    FogField(const FogVolume& volume, const VolumeOptions& options);
    ~FogField();
    FogField(const FogField&) = delete;
    FogField& operator=(const FogField&) = delete;

    /// Caches transmittance(p, probe), the transmittance from p to the light, at every voxel centre p of the
    /// density's active voxels and their 26 neighbours (all that trilinear lookups of fog read), computed on
    /// up to `nthreads` threads; FogProbe::at then interpolates it. Each voxel's value depends on its position
    /// only, so the cache does not depend on nthreads.
    void cacheLightTransmittance(const std::function<double(const Imath::V3d&, FogProbe&)>& transmittance,
                                 int nthreads);

private:
    friend class FogProbe;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// One thread's view of a FogField: OpenVDB's accessors and ray intersectors are not thread-safe.
class FogProbe {
public:
    explicit FogProbe(const FogField& field);
    ~FogProbe();
    FogProbe(const FogProbe&) = delete;
    FogProbe& operator=(const FogProbe&) = delete;

    /// spans ← the stretches of origin + s·unitDirection, s ≥ 0, through leaf nodes (or tiles) holding active
    /// density or its 26 neighbours, so that every point of non-zero trilinear density lies inside; front to
    /// back. OpenVDB's VolumeRayIntersector.
    void activeSpans(const Imath::V3d& origin, const Imath::V3d& unitDirection, std::vector<RaySpan>& spans);

    /// σt at world point p, trilinear.
    double extinction(const Imath::V3d& p);
    /// Everything at world point p, trilinear in each grid through its own transform.
    FogPoint at(const Imath::V3d& p);

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// Writes the float fog-volume grid `gridName` to the VDB file `path`: `count` voxels along each axis, voxel
/// (i, j, k) the cube of edge `voxelSize` whose lowest corner is corner + (i, j, k)·voxelSize, holding
/// density(its centre); voxels of density 0 stay inactive. The grid's transform carries the corner.
bool writeFogGrid(const std::string& path, const std::string& gridName, const Imath::V3d& corner,
                  const Imath::V3i& count, double voxelSize, const std::function<float(const Imath::V3d&)>& density,
                  std::string* error);

}  // namespace focus::detail
