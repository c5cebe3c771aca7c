// refocus(): thin-lens rays marched through a deep image, sampled uniformly (the baseline) or adaptively
// (Soler et al. 2009 §3.4, in refocus_adaptive.cpp).
#include "focus/refocus.h"

#include <OpenImageIO/parallel.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/timer.h>

#include <cmath>
#include <string>
#include <vector>

#include "focus/defocus.h"
#include "refocus/deep_ray_march.h"
#include "frequency/maps.h"
#include "util/parallel.h"
#include "util/progress.h"
#include "refocus/adaptive.h"

namespace focus {

namespace {

/// Uniform sampling's most rays per pixel, as renderThinLens's.
constexpr int kMostSamplesPerPixel = 1 << 20;
/// The reconstruction's most neighbours: each rebuilt pixel searches and weighs twice as many where sparse.
constexpr int kMostNeighbours = 1024;

/// The steepest view of a surface a point sample's depth tolerance allows for (see refocus.h).
constexpr double kSteepestSurface_deg = 75.0;

/// ±½ px of a surface seen at kSteepestSurface_deg, relative to its depth: ½·tan θ / f_px.
double defaultTolerance(const Lens& lens, int fullWidth_px)
{
    const double focal_px = lens.focalLength_mm * pixelsPerMillimetre(lens, fullWidth_px);
    return 0.5 * std::tan(kSteepestSurface_deg * M_PI / 180.0) / focal_px;
}

/// Every pixel of roi: the mean of `spp` rays from multi-jittered film points in it and lens points on the disc
/// (two differently seeded patterns, as renderThinLens draws them).
long long refocusUniform(OIIO::ImageBuf& out, const detail::DeepRayMarcher& marcher, const RefocusOptions& options,
                         OIIO::ROI roi, int nthreads)
{
    const size_t nch = marcher.channels().size();
    const int n = options.spp;
    detail::Progress done(options.progress, roi.height());
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y64) {
        const int y = int(y64);
        std::vector<double> sum(nch);
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            marcher.tracePixel(x, y, n, options.seed, 1, sum.data());
            float* pixel = static_cast<float*>(out.pixeladdr(x, y));
            for (size_t c = 0; c < nch; ++c)
                pixel[c] = float(sum[c]);
        }
        done.add(1);
    }, detail::parallelItems(nthreads));
    return (long long)roi.npixels() * n;
}

std::string validate(const Lens& lens, const RefocusOptions& options)
{
    if (std::string why = validateLens(lens); !why.empty())
        return why;
    if (!options.adaptive && (options.spp < 1 || options.spp > kMostSamplesPerPixel))
        return OIIO::Strutil::fmt::format("spp must lie in 1–{} (got {})", kMostSamplesPerPixel, options.spp);
    if (options.adaptive && !(options.frequency.quality > 0.0))
        return "quality k must be positive";
    if (options.adaptive && (options.neighbours < 1 || options.neighbours > kMostNeighbours))
        return OIIO::Strutil::fmt::format("neighbours must lie in 1–{} (got {})", kMostNeighbours, options.neighbours);
    if (options.adaptive
        && (options.frequency.maxLensSamples < 1 || options.frequency.maxLensSamples > kMostSamplesPerPixel))
        return OIIO::Strutil::fmt::format("the most lens samples N_l (nl) must lie in 1–{} (got {})", kMostSamplesPerPixel,
                                          options.frequency.maxLensSamples);
    if (options.adaptive && options.pilotRays < 1)
        return "pilot rays must be at least 1 (got " + std::to_string(options.pilotRays) + ")";
    if (!(options.minDensity > 0.0))
        return "the least image-sample density must be positive";
    if (!(options.densityScale >= 0.0 && options.densityScale <= 1.0))
        return OIIO::Strutil::fmt::format("the density scale must lie in 0–1 (got {})", options.densityScale);
    return {};
}

}  // namespace

bool refocus(OIIO::ImageBuf& dst, const OIIO::ImageBuf& deepSrc, const Lens& lens, const RefocusOptions& options,
             OIIO::ROI roi, int nthreads)
{
    OIIO::Timer timer;
    if (const std::string why = validate(lens, options); !why.empty()) {
        dst.errorfmt("refocus: {}", why);
        return false;
    }
    if (!roi.defined())
        roi = OIIO::get_roi_full(deepSrc.spec());
    if (const double rays = double(roi.npixels()) * options.spp; !options.adaptive && rays > kMostLensRays) {
        dst.errorfmt("refocus: {}x{} pixels at spp={} are {:.3g} lens rays, more than the {:.3g} a frame may take",
                     roi.width(), roi.height(), options.spp, rays, kMostLensRays);
        return false;
    }
    OIIO::ImageBuf finite;
    const long long nonFinite = fixNonFinite(
        finite, deepSrc, findDepthChannel(deepSrc.spec(), options.samples.depthChannel, nullptr), options.nonFinite,
        nthreads);
    const OIIO::ImageBuf& input = nonFinite > 0 ? finite : deepSrc;
    OIIO::ImageBuf samples;
    if (!toDeepSamples(samples, input, lens, options.samples, nullptr, {}, nthreads)) {
        dst.errorfmt("refocus: {}", samples.geterror());
        return false;
    }
    const OIIO::ImageSpec& spec = samples.spec();
    const double tolerance =
        options.depthTolerance > 0.0 ? options.depthTolerance : defaultTolerance(lens, spec.full_width);
    const detail::DeepRayMarcher marcher(samples, lens, tolerance);
    roi.chbegin = 0, roi.chend = int(marcher.channels().size());
    std::vector<std::string> names;
    for (int c : marcher.channels())
        names.push_back(spec.channelnames[size_t(c)]);
    OIIO::ImageSpec outSpec = detail::mapSpec(deepSrc.spec(), roi, names);
    for (size_t c = 0; c < marcher.channels().size(); ++c)
        if (marcher.channels()[c] == spec.alpha_channel)
            outSpec.alpha_channel = int(c);
    OIIO::ImageBuf out(outSpec);
    RefocusStats stats;
    if (options.adaptive) {
        if (!detail::refocusAdaptive(out, input, marcher, lens, options, roi, nthreads, stats)) {
            dst.errorfmt("refocus: {}", out.geterror());
            return false;
        }
    } else {
        stats.image_samples = (long long)roi.npixels();
        stats.lens_rays = refocusUniform(out, marcher, options, roi, nthreads);
    }
    dst = std::move(out);
    stats.nonFiniteSamples = nonFinite;
    stats.seconds = timer();
    if (options.stats)
        *options.stats = stats;
    return true;
}

}  // namespace focus
