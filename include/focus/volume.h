// OpenVDB fog volumes (smoke, fog, fire) as deep volume samples for the camera of the surface renders, so
// that ImageBufAlgo::deep_merge and a deep refocus treat fog and surfaces alike: fog in front of and behind
// the focus plane then blurs as it should, which a flattened composite cannot do.
//
// Each pixel's primary ray (through the pixel centre, as renderDeep's with supersample 1) is marched through
// the density grid's active spans in steps; a step of extinction σt (per scene unit) and length h has opacity
// 1 − exp(−σt·h) (Beer–Lambert) and sends back emission plus single scattering of one directional light,
// itself dimmed by the fog between the step and the light. The VDB's world space is taken to be the camera's
// scene space, in the camera's scene units. ImageBufAlgo style: errors go to dst.errorfmt(), results never
// depend on nthreads.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Imath/ImathColor.h>
#include <Imath/ImathVec.h>
#include <OpenImageIO/imagebuf.h>

#include "focus/volume_camera.h"

namespace focus {

namespace detail {
struct FogGrids;  // the OpenVDB grids, behind a pointer so that only src/volume/vdb/ includes OpenVDB
}

/// Which grids of a VDB file make the fog. Empty = not used; a named grid the file lacks is an error.
struct FogGridNames {
    std::string density = "density";  ///< float: extinction per scene unit (× VolumeOptions::densityScale)
    std::string emission;             ///< float: emitted radiance per scene unit of path (× emissionScale)
    std::string colour;               ///< vec3 (Houdini's "Cd"): the scattering albedo, per voxel
};

/// A fog volume read from a VDB file.
struct FogVolume {
    std::string source;       ///< the file
    double voxelSize = 0.0;   ///< the density grid's, in world (scene) units
    std::shared_ptr<const detail::FogGrids> grids;
};

/// Reads the grids `names` of the VDB file `path`. Grids may have any linear transform with cubic voxels
/// (index ↔ world is the grid's own). The file is checked before OpenVDB reads it: a regular file whose
/// header, metadata and grid descriptors agree with its length, whose grids' recorded size in memory fits
/// `maxMemory_bytes` (0 = defaultMaxMemory_bytes()). False with a one-line *error "PATH: what is wrong" (no
/// such file or grid, not a regular file, damaged, too large, the grids it has, a grid of the wrong type, a
/// frustum transform).
bool readFogVolume(const std::string& path, const FogGridNames& names, FogVolume& volume, std::string* error,
                   uint64_t maxMemory_bytes = 0);

/// names ← the names of the grids in the VDB file `path`, in file order, without reading their voxels; the
/// file is checked first as by readFogVolume.
bool listFogGrids(const std::string& path, std::vector<std::string>& names, std::string* error,
                  uint64_t maxMemory_bytes = 0);

struct VolumeOptions {
    double densityScale = 1.0;   ///< σt = densityScale × density
    double emissionScale = 1.0;  ///< emitted radiance per scene unit = emissionScale × emission
    Imath::C3f albedo{1.0f};     ///< scattering albedo σs/σt where the volume has no colour grid
    /// Towards the directional light (any length). Its intensity follows SceneLight's convention with the
    /// isotropic phase function's 1/4π folded in: unshadowed fog of albedo 1 scatters `lightIntensity`.
    Imath::V3d lightDirection{0.0, 1.0, -1.0};
    Imath::C3f lightIntensity{1.0f};
    Imath::C3f ambient{0.0f};    ///< light reaching every point of the fog unshadowed, as Scene::ambient
    /// March step along a ray, scene units; 0 = half the density grid's voxel. At least a sixteenth of the
    /// voxel: the density is trilinear inside a voxel, so finer steps only cost time.
    double step = 0.0;
    /// No deep sample's alpha exceeds this: steps are merged into a sample while its alpha stays below it and
    /// a denser step is split. 0.25 keeps 1 − alpha ≥ 0.75, where half floats still resolve it to 2⁻¹¹ (≈ 0.07%),
    /// so thick fog written as half neither saturates nor loses its transmittance.
    float maxSampleAlpha = 0.25f;
    /// No sample spans more depth than this (scene units), so a refocus sees thin fog at its several depths;
    /// 0 = 8 steps.
    double maxSampleThickness = 0.0;
    /// What the image and its deep samples may take; 0 = defaultMaxMemory_bytes() (image_io.h).
    uint64_t maxMemory_bytes = 0;
    /// Called with the share done (0–1), by one thread at a time, the last call with 1; may be empty.
    std::function<void(float)> progress;
};

/// dst ← a deep image (R, G, B, A premultiplied, Z, ZBack) of `volume` through `camera`: volume samples
/// (Z < ZBack, planar depths along the optical axis, scene units), sorted and non-overlapping, none with
/// alpha above options.maxSampleAlpha; a pixel whose ray misses the fog has none. A ray stops once its
/// transmittance falls below 1e-6. The samples are held within options.maxMemory_bytes: a maxSampleAlpha that
/// lets one pixel need more is refused before the march, and the march stops, failing, once the frame's
/// samples would need more. `roi` selects pixels of the full frame (default all); dst gets that data
/// window and the camera attributes of render.h, so deep_merge with renderDeep's output of the same camera
/// lines up.
bool volumeToDeep(OIIO::ImageBuf& dst, const FogVolume& volume, const VolumeCamera& camera,
                  const VolumeOptions& options = {}, OIIO::ROI roi = {}, int nthreads = 0);

/// dst ← flat R, G, B, A (premultiplied) of the same march as volumeToDeep, composited directly along each
/// ray: the reference ImageBufAlgo::flatten of volumeToDeep's output must reproduce.
bool renderVolume(OIIO::ImageBuf& dst, const FogVolume& volume, const VolumeCamera& camera,
                  const VolumeOptions& options = {}, OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
