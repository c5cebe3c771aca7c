// --refocus replaces the top image (deep, or flat with depth) with thin-lens rays marched through it: uniform
// stratified lens sampling (adaptive=0, the baseline) or the adaptive sampling of Soler et al. 2009 §3.4
// (adaptive=1). With the global --stats it prints {image_samples, lens_rays, seconds} as JSON on stdout.
#include "focus/camera.h"
#include "focus/cli/command.h"
#include "focus/refocus.h"

#include <OpenImageIO/strutil.h>

#include <nlohmann/json.hpp>

#include <limits>
#include <optional>

namespace {

const std::vector<std::pair<std::string, std::string>> kRefocusModifiers = {
    {"adaptive", "0 = uniform stratified lens sampling at every pixel (default), 1 = Soler et al. 2009 §3.4"},
    {"spp", "adaptive=0: lens rays per pixel, 1–1048576 (default 64; pixels × spp at most 1e10)"},
    {"quality", "adaptive=1: k of eq. 6, n = k·(σ²)^(1/1.5) rays per pixel, shared by its image samples (default 1000)"},
    {"neighbours", "adaptive=1: samples each pixel's reconstruction weighs, 1–1024 (default 8; twice as many where "
                   "sparse)"},
    {"mindensity", "adaptive=1: the least image samples per square pixel (default 0.25; 1: every pixel its own)"},
    {"densityscale", "adaptive=1: ρ scaled by this, 0–1, before mindensity (default 1; lower shares more rays, "
                     "the check and each sampled pixel's ⌊ρ⌋ strata keeping edges and texture)"},
    {"check", "adaptive=1: 1 = pixels a defocused proxy shows the reconstruction would miss get their own sample "
              "(default); 0 = ρ alone"},
    {"pilot", "adaptive=1: most rays a pixel traces before their measured variance re-decides n (default 16)"},
    {"refine", "adaptive=1: 1 = n by the pilot's measured variance, the prediction/16 a floor (default); 0 = as predicted"},
    {"grid", "adaptive=1: the estimator's grid spacing, px (default 4)"},
    {"ns", "adaptive=1: most image samples per square pixel, N_s (default 4)"},
    {"nl", "adaptive=1: the most n of eq. 6, N_l, 1–1048576 (default 2500)"},
    {"spectrum", "adaptive=1: the estimator's frequency samples per spectrum (default 256)"},
    {"tolerance", "a point sample's depth half-thickness relative to its depth (default ½·tan 75° / f_px)"},
    {"seed", "the sample patterns' seed (default 0)"},
    {"z", "depth channel of a flat input (default Z, else depth.Z)"},
    {"nonfinite", "samples with NaN/Inf colour: drop (default; they are not seen) or clamp (NaN -> 0, Inf -> the "
                  "channel's largest finite value)"},
};

/// The most rays a pixel may trace with adaptive=0, as --render:mode=thinlens allows.
constexpr int kMostRaysPerPixel = 1 << 20;

bool readOptions(const focus::Modifiers& m, focus::RefocusOptions& options, std::string& why)
{
    int seed = 0;
    options.samples.depthChannel = m.get("z");
    options.frequency.samples = options.samples;
    const bool ok = m.getFlag("adaptive", options.adaptive, &why)
                    && m.getInt("spp", options.spp, 1, kMostRaysPerPixel, &why)
                    && m.getNumber("quality", options.frequency.quality, &why)
                    && m.getInt("neighbours", options.neighbours, &why)
                    && m.getNumber("mindensity", options.minDensity, &why)
                    && m.getNumber("densityscale", options.densityScale, &why)
                    && m.getInt("pilot", options.pilotRays, &why) && m.getFlag("refine", options.refine, &why)
                    && m.getFlag("check", options.checkReconstruction, &why)
                    && m.getInt("grid", options.frequency.grid_px, &why)
                    && m.getNumber("ns", options.frequency.maxImageDensity, &why)
                    && m.getInt("nl", options.frequency.maxLensSamples, &why)
                    && m.getInt("spectrum", options.frequency.spectrumSamples, &why)
                    && m.getNumber("tolerance", options.depthTolerance, 0.0, std::numeric_limits<double>::max(), &why)
                    && m.getInt("seed", seed, 0, std::numeric_limits<int>::max(), &why);
    options.seed = uint32_t(seed);
    if (!ok)
        return false;
    const std::optional<focus::NonFinitePolicy> policy = focus::parseNonFinitePolicy(m.get("nonfinite", "drop"));
    if (!policy) {
        why = "nonfinite=" + m.get("nonfinite") + " is not drop or clamp";
        return false;
    }
    options.nonFinite = *policy;
    return true;
}

bool runRefocus(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&)
{
    focus::StackImage* top = s.top("--refocus");
    if (!top)
        return false;
    focus::Lens lens;
    if (!s.lensFor("--refocus", *top, lens))
        return false;
    std::string why;
    focus::RefocusOptions options;
    focus::RefocusStats stats;
    options.stats = &stats;
    if (!readOptions(m, options, why))
        return s.fail("--refocus: " + why);
    options.progress = s.progress("refocus");
    auto result = std::make_shared<OIIO::ImageBuf>();
    if (!focus::refocus(*result, *top->buf, lens, options, {}, s.nthreads))
        return s.fail("--refocus " + top->name + ": " + result->geterror());
    s.info(OIIO::Strutil::fmt::format("refocus: {} image samples, {} lens rays, {:.3f} s", stats.image_samples,
                                      stats.lens_rays, stats.seconds));
    if (stats.nonFiniteSamples > 0)
        s.warn(OIIO::Strutil::fmt::format("--refocus: {} {} samples with NaN or infinite colour",
                                          options.nonFinite == focus::NonFinitePolicy::Drop ? "dropped" : "clamped",
                                          stats.nonFiniteSamples));
    if (s.stats)
        s.out << nlohmann::json{{"command", "--refocus"},
                                {"adaptive", options.adaptive},
                                {"image_samples", stats.image_samples},
                                {"lens_rays", stats.lens_rays},
                                {"seconds", stats.seconds}}
                     .dump()
              << "\n";
    top->buf = std::move(result);
    top->name = "refocus(" + top->name + ")";
    return true;
}

focus::CommandRegistrar refocusCommand{focus::Command{
    "--refocus", "", 0,
    "Refocus the top image (deep, or flat with depth) by marching thin-lens rays through it, through --lens or "
    "the lens in its header",
    kRefocusModifiers, runRefocus, /*wholeFrame=*/true}};

}  // namespace
