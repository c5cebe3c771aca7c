// The stage-one renderer (Potmesil & Chakravarty §3.1): a ray tracer that draws a Scene through its pinhole
// camera as flat RGBA + Z + id or as deep samples, or through a thin lens as the ground truth a post-process
// refocus is judged against. ImageBufAlgo style: errors go to dst.errorfmt(), results never depend on nthreads.
//
// Every image carries its camera in the OpenEXR standard attributes "worldToCamera", "worldToNDC",
// "screenWindowWidth", "screenWindowCenter" and "pixelAspectRatio" (screen space is the plane z = 1 of camera
// space, so screenWindowWidth = film-back width / focal length), plus "focalLength" and "focus:sensorWidth"
// (mm) and "focus:sceneUnits" (the unit of Z and of the matrices).
#pragma once
#include <cstdint>
#include <functional>

#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"
#include "focus/scene.h"

namespace focus {

/// What a render did, for reporting speed. Shadow rays are the rays towards the lights.
struct RenderStats {
    long long cameraRays = 0;
    long long shadowRays = 0;
    double seconds = 0.0;
};

struct PinholeOptions {
    int width = 0;   ///< pixels; 0 = the scene camera's (the film-back width stays, so the field of view does)
    int height = 0;  ///< pixels; 0 = the scene camera's
    /// Rays per pixel along each axis: n×n jittered in their strata; 1 = one ray through the pixel centre.
    int supersample = 1;
    uint32_t seed = 0;  ///< the jitter's; each pixel draws from its own stream
    uint64_t maxMemory_bytes = 0;  ///< what the image may take; 0 = defaultMaxMemory_bytes() (image_io.h)
    /// Called with the share done (0–1), by one thread at a time, the last call with 1; may be empty.
    std::function<void(float)> progress;
    RenderStats* stats = nullptr;
};

/// Which surfaces a deep pixel keeps.
enum class DeepHits {
    /// What the pixel's rays see: a ray stops once opaque (production renderers' deep output); anti-aliased
    /// edges hold both sides. Sample alphas are set so that compositing them over one another gives the
    /// pinhole render exactly.
    Visible,
    /// Every shape along the rays, hidden ones too, each as if rendered in a pass of its own and the passes
    /// deep-merged (as with separately rendered layers): within a shape a ray stops once opaque, other shapes
    /// never hide it. With one ray a pixel flattening gives the pinhole render; with more, a sample averages
    /// its surface over the whole pixel, hidden part included, so at edges the flattened colour differs from
    /// the pinhole render's as merged passes differ from a render of the whole.
    All,
};

struct DeepOptions : PinholeOptions {
    DeepHits hits = DeepHits::Visible;
};

struct ThinLensOptions {
    int width = 0;   ///< as PinholeOptions
    int height = 0;
    int samplesPerPixel = 64;  ///< rays per pixel, each from its own point of the film pixel and of the lens
    uint32_t seed = 0;         ///< each pixel draws from its own stream
    /// Add a channel "lensvariance": the variance (unbiased, mean over R, G, B) of the radiance over
    /// samplesPerPixel more rays, from the pixel's centre through the same lens points — the integrand of the
    /// aperture integral, what Soler et al. 2009 §4.1 measure to validate a predicted lens variance.
    bool lensVariance = false;
    uint64_t maxMemory_bytes = 0;  ///< as PinholeOptions
    /// Called with the share done (0–1), by one thread at a time, the last call with 1; may be empty.
    std::function<void(float)> progress;
    RenderStats* stats = nullptr;
};

/// dst ← channels R, G, B, A (premultiplied, linear), Z (planar depth along the optical axis, scene units) and
/// id (1 + the index of the shape in Scene::shapes, 0 for none) of `scene` through its pinhole camera. Z and id
/// are those of the nearest surface any of the pixel's rays meet (a min filter, as renderers give depth);
/// Z = +inf and id = 0 where no ray meets one. `roi` selects pixels of the full frame (default: all); dst is
/// reset to that data window, float, its display window the full frame.
bool renderPinhole(OIIO::ImageBuf& dst, const Scene& scene, const PinholeOptions& options = {}, OIIO::ROI roi = {},
                   int nthreads = 0);

/// dst ← a deep image (ImageSpec::deep) with channels R, G, B, A (premultiplied), Z and ZBack of the surfaces
/// the pinhole render's rays meet. Samples are points (ZBack = Z) at the coverage-weighted mean depth of one
/// surface within the pixel, sorted front to back, none overlapping: tidy in OpenEXR's sense. The pixel's rays
/// are the pinhole render's, so with DeepHits::Visible ImageBufAlgo::flatten(dst) gives renderPinhole's RGBA.
bool renderDeep(OIIO::ImageBuf& dst, const Scene& scene, const DeepOptions& options = {}, OIIO::ROI roi = {},
                int nthreads = 0);

/// Why `lens` cannot stand in for the scene's camera in renderThinLens (its focal length, film back or scene
/// units differ from the scene's, or it is invalid); empty when it can. The same numbers on both sides keep the
/// thin-lens render and a post-process refocus of the pinhole render comparable.
std::string lensMismatch(const Lens& lens, const Scene& scene);

/// dst ← R, G, B, A of `scene` seen through the thin lens `lens` (distributed ray tracing over its aperture):
/// the ground truth of a refocus. The field of view is the pinhole camera's (CocModel::FixedFieldOfView): a
/// film point looks along its pinhole ray, which meets the focus plane (planar depth lens.focusDistance_mm)
/// at P; its rays leave points of the lens disc of diameter focal/n in the plane z = 0 and pass through P. A
/// point at planar depth z thus spreads into a disc of diameter circleOfConfusion_px. Pixel and lens samples
/// are stratified (correlated multi-jitter) and seeded per pixel; the attributes "focus" (m) and "FNumber"
/// (OIIO's name for OpenEXR's "aperture") are added. Fails when lensMismatch() is not empty.
bool renderThinLens(OIIO::ImageBuf& dst, const Scene& scene, const Lens& lens, const ThinLensOptions& options = {},
                    OIIO::ROI roi = {}, int nthreads = 0);

}  // namespace focus
