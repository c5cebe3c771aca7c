#include "volume/fog_render.h"

#include "util/progress.h"

#include <atomic>
#include <cmath>

#include <OpenImageIO/imagebufalgo_util.h>
#include <OpenImageIO/strutil.h>

namespace focus::detail {

namespace {

/// Calls visit(s0, s1) for the steps of at most `step` that evenly divide each active span of
/// origin + s·unitDirection, front to back, until visit returns false. Neighbouring steps share their ends
/// exactly, so steps that touch can be told from a gap between spans.
template <class Visit>
void forEachStep(FogProbe& probe, const Imath::V3d& origin, const Imath::V3d& unitDirection, double step,
                 std::vector<RaySpan>& spans, Visit&& visit)
{
    probe.activeSpans(origin, unitDirection, spans);
    for (const RaySpan& span : spans) {
        const int n = std::max(1, int(std::ceil((span.end - span.begin) / step)));
        const double length = (span.end - span.begin) / n;
        for (int i = 0; i < n; ++i)
            if (!visit(span.begin + i * length, i + 1 == n ? span.end : span.begin + (i + 1) * length))
                return;
    }
}

}  // namespace

FogRender::FogRender(const FogVolume& volume, const VolumeCamera& camera, const VolumeOptions& options)
    : field_(volume, options), options_(options)
{
    frame_.camera = camera.camera;
    frame_.units = camera.units;
}

bool FogRender::prepare(const FogVolume& volume, const VolumeCamera& camera, const VolumeOptions& options,
                        const OIIO::ROI& roi, double bytesPerPixel, int nthreads, std::unique_ptr<FogRender>& render,
                        std::string* error)
{
    if (!volume.grids) {
        *error = "the volume has not been read";
        return false;
    }
    const bool lit = options.lightIntensity != Imath::C3f(0.0f);
    if (!(options.step >= 0.0) || !std::isfinite(options.step)) {
        *error = OIIO::Strutil::fmt::format("the step {} is not a positive length (0 = half a voxel)", options.step);
        return false;
    }
    if (options.step > 0.0 && options.step < volume.voxelSize / kFinestStepsPerVoxel) {
        *error = OIIO::Strutil::fmt::format("the step {} is finer than 1/{} of the voxel ({}): the density is "
                                            "trilinear inside a voxel, finer steps only cost time",
                                            options.step, kFinestStepsPerVoxel, volume.voxelSize);
        return false;
    }
    if (lit && !(options.lightDirection.length() > 0.0)) {
        *error = "the light direction is zero";
        return false;
    }
    std::unique_ptr<FogRender> r(new FogRender(volume, camera, options));
    if (!setUpFilm(r->frame_, 0, 0, roi, bytesPerPixel, options.maxMemory_bytes, r->film_, error))
        return false;
    r->step_ = options.step > 0.0 ? options.step : 0.5 * volume.voxelSize;
    if (lit) {
        r->towardsLight_ = options.lightDirection.normalized();
        r->field_.cacheLightTransmittance(
            [&](const Imath::V3d& p, FogProbe& probe) { return std::exp(-r->opticalDepthToLight(probe, p)); },
            nthreads);
    }
    render = std::move(r);
    return true;
}

OIIO::ImageSpec FogRender::spec(const std::vector<std::string>& channels, bool deep) const
{
    return filmSpec(frame_, film_, channels, deep);
}

void FogRender::marchPixels(int nthreads, const std::function<void(float)>& progress,
                            const std::function<bool(int, int, const std::vector<FogStep>&)>& pixel) const
{
    const OIIO::paropt tiles(nthreads, OIIO::paropt::SplitDir::Tile, 1024);  // 8×8-pixel tiles, as the renderer's
    std::atomic<bool> stopped{false};
    Progress done(progress, int64_t(film_.roi.npixels()));
    OIIO::ImageBufAlgo::parallel_image(film_.roi, tiles, [&](OIIO::ROI tile) {
        FogProbe probe(field_);
        std::vector<FogStep> steps;
        for (int y = tile.ybegin; y < tile.yend && !stopped; ++y)
            for (int x = tile.xbegin; x < tile.xend && !stopped; ++x) {
                marchCameraRay(probe, film_.worldRay(Imath::V3d(0.0), film_.pinholeDirection(x + 0.5, y + 0.5)),
                               steps);
                if (!pixel(x, y, steps))
                    stopped = true;
            }
        done.add(int64_t(tile.npixels()));
    });
}

void FogRender::marchCameraRay(FogProbe& probe, const Ray& ray, std::vector<FogStep>& steps) const
{
    steps.clear();
    // The ray's direction is scaled so that t is planar depth: world distance s along its unit direction is
    // t·|direction|.
    const double perDepth = ray.direction.length();
    const Imath::V3d unit = ray.direction / perDepth;
    std::vector<RaySpan> spans;
    double transmittance = 1.0;
    forEachStep(probe, ray.origin, unit, step_, spans, [&](double s0, double s1) {
        FogStep step = shade(probe.at(ray.origin + unit * (0.5 * (s0 + s1))), s1 - s0);
        step.zFront = s0 / perDepth;
        step.zBack = s1 / perDepth;
        steps.push_back(step);
        transmittance *= 1.0 - step.alpha;
        return transmittance >= kOpaqueTransmittance;
    });
}

double FogRender::opticalDepthToLight(FogProbe& probe, const Imath::V3d& p) const
{
    const double opaque = -std::log(kOpaqueTransmittance);
    std::vector<RaySpan> spans;
    double depth = 0.0;
    forEachStep(probe, p, towardsLight_, step_, spans, [&](double s0, double s1) {
        depth += probe.extinction(p + towardsLight_ * (0.5 * (s0 + s1))) * (s1 - s0);
        return depth < opaque;
    });
    return depth;
}

FogStep FogRender::shade(const FogPoint& point, double length) const
{
    // A homogeneous slab of optical depth τ: opacity a = 1 − e^−τ; light made inside at a constant rate and
    // dimmed by the slab in front of where it is made leaves as rate · length · a/τ.
    const double tau = point.extinction * length;
    FogStep step;
    step.alpha = -std::expm1(-tau);
    const double escaping = tau > 0.0 ? step.alpha / tau : 1.0;
    const Imath::C3f incident = options_.lightIntensity * float(point.lightTransmittance) + options_.ambient;
    const Imath::C3f scattered = point.albedo * incident;  // the phase function's 1/4π is in the intensity
    step.colour = ColourD(scattered.x, scattered.y, scattered.z) * step.alpha
                  + ColourD(point.emission * length * escaping);
    return step;
}

}  // namespace focus::detail
