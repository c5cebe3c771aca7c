// A volume render set up: the camera's film, the fog ready to sample (light transmittance cached) and the
// march. Rays step at fixed lengths over the active spans, each step a homogeneous slab at its midpoint whose
// Beer–Lambert opacity, emission and single scattering are integrated over it exactly. The deep and the flat
// volume renders share this march step for step, so flattening the one gives the other.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Imath/ImathColor.h>

#include "render/film.h"
#include "volume/vdb/fog_grids.h"

namespace focus::detail {

/// A ray stops once its transmittance is below this: nothing behind could show, even a bright emitter.
constexpr double kOpaqueTransmittance = 1e-6;

/// The finest march step, in steps per voxel (VolumeOptions::step).
constexpr int kFinestStepsPerVoxel = 16;

/// Colour as the march accumulates it.
using ColourD = Imath::Color3<double>;

/// One step of a camera ray through fog: planar depths [zFront, zBack), its opacity and the premultiplied
/// light it sends towards the camera (before the fog in front of it dims that).
struct FogStep {
    double zFront = 0.0;
    double zBack = 0.0;
    double alpha = 0.0;
    ColourD colour{0.0};
};

class FogRender {
public:
    /// render ← `volume` through `camera` for the pixels `roi` (undefined = all), each taking `bytesPerPixel`.
    /// Fails with a one-line *error for a camera that makes no image, pixels past options.maxMemory_bytes, or a
    /// bad step or light direction.
    static bool prepare(const FogVolume& volume, const VolumeCamera& camera, const VolumeOptions& options,
                        const OIIO::ROI& roi, double bytesPerPixel, int nthreads, std::unique_ptr<FogRender>& render,
                        std::string* error);

    const OIIO::ROI& roi() const { return film_.roi; }
    double step() const { return step_; }  ///< scene units
    /// The float spec of the render's pixels with `channels`, carrying the camera (render.h's attributes).
    OIIO::ImageSpec spec(const std::vector<std::string>& channels, bool deep) const;

    /// Calls pixel(x, y, steps) for every pixel of roi() on up to `nthreads` threads, `steps` being the fog
    /// steps of the ray through the pixel's centre, front to back, until its transmittance is below
    /// kOpaqueTransmittance. Once a call returns false the pixels left are skipped. The share of pixels done goes
    /// to `progress` (may be empty).
    void marchPixels(int nthreads, const std::function<void(float)>& progress,
                     const std::function<bool(int, int, const std::vector<FogStep>&)>& pixel) const;

private:
    FogRender(const FogVolume& volume, const VolumeCamera& camera, const VolumeOptions& options);
    void marchCameraRay(FogProbe& probe, const Ray& ray, std::vector<FogStep>& steps) const;
    double opticalDepthToLight(FogProbe& probe, const Imath::V3d& p) const;
    FogStep shade(const FogPoint& point, double length) const;

    Scene frame_;  ///< only the camera and units: what filmSpec records
    Film film_;
    FogField field_;
    VolumeOptions options_;
    double step_ = 0.0;        ///< scene units
    Imath::V3d towardsLight_;  ///< unit
};

}  // namespace focus::detail
