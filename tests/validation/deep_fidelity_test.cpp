// Occlusion at silhouettes, against the ground truth (the renderer's thin-lens image): eq. 22 on the flat
// render, the layered processor on the flat render, on a deep render that stops at the first opaque surface
// (hits=visible) and on one that keeps every surface (hits=all, as merged deep passes). Issue #4's comparison.
#include "focus/defocus.h"
#include "focus/render.h"
#include "focus/scene.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <iostream>

#include "test_support.h"

using focus::test::bandMeanSquare;
using focus::test::loadSample;
using focus::test::sceneLens;
using focus::test::silhouetteBand;

namespace {

/// The ground truth and its own noise: the mean of two thin-lens renders with different seeds, and the mean
/// square of that mean's noise, ((T1 − T2)/2)² (each render's noise is independent, of equal variance).
struct Truth {
    OIIO::ImageBuf image;
    OIIO::ImageBuf first, second;
};

/// RMSE of `a` against the noise-free truth: the measured mean square less the truth's own noise.
struct Rmse {
    double raw = 0.0, denoised = 0.0;
};

Rmse bandRmse(const OIIO::ImageBuf& a, const Truth& truth, const std::vector<bool>& band)
{
    const double measured = bandMeanSquare(a, truth.image, band);
    const double noise = bandMeanSquare(truth.first, truth.second, band, 0.5);
    return {std::sqrt(measured), std::sqrt(std::max(0.0, measured - noise))};
}

/// The renders every comparison of one scene shares.
struct Inputs {
    OIIO::ImageBuf pinhole, visible, all;
};

Inputs renderInputs(const focus::Scene& scene, int width, int height)
{
    focus::DeepOptions options;
    options.width = width;
    options.height = height;
    options.supersample = 6;
    Inputs in;
    EXPECT_TRUE(focus::renderPinhole(in.pinhole, scene, options)) << in.pinhole.geterror();
    EXPECT_TRUE(focus::renderDeep(in.visible, scene, options)) << in.visible.geterror();
    options.hits = focus::DeepHits::All;
    EXPECT_TRUE(focus::renderDeep(in.all, scene, options)) << in.all.geterror();
    return in;
}

struct Comparison {
    Rmse eq22, layeredFlat, deepVisible, deepAll;
};

OIIO::ImageBuf refocus(const OIIO::ImageBuf& src, const focus::Lens& lens, focus::DefocusMethod method,
                       double& maxCocDiameter_px)
{
    focus::DefocusOptions options;
    options.method = method;
    focus::DefocusStats stats;
    options.stats = &stats;
    OIIO::ImageBuf out;
    EXPECT_TRUE(focus::defocus(out, src, lens, options)) << out.geterror();
    maxCocDiameter_px = std::max(maxCocDiameter_px, stats.maxCocDiameter_px);
    return out;
}

Comparison compare(const focus::Scene& scene, const Inputs& in, const focus::Lens& lens, int spp,
                   const std::string& label)
{
    focus::ThinLensOptions tl;
    tl.width = in.pinhole.spec().width;
    tl.height = in.pinhole.spec().height;
    tl.samplesPerPixel = spp / 2;
    Truth truth;
    tl.seed = 1;
    EXPECT_TRUE(focus::renderThinLens(truth.first, scene, lens, tl)) << truth.first.geterror();
    tl.seed = 2;
    EXPECT_TRUE(focus::renderThinLens(truth.second, scene, lens, tl)) << truth.second.geterror();
    truth.image = OIIO::ImageBufAlgo::mul(OIIO::ImageBufAlgo::add(truth.first, truth.second), 0.5f);
    double coc_px = 0.0;
    const OIIO::ImageBuf eq22 = refocus(in.pinhole, lens, focus::DefocusMethod::Potmesil, coc_px);
    const OIIO::ImageBuf flat = refocus(in.pinhole, lens, focus::DefocusMethod::Layered, coc_px);
    const OIIO::ImageBuf visible = refocus(in.visible, lens, focus::DefocusMethod::Layered, coc_px);
    const OIIO::ImageBuf all = refocus(in.all, lens, focus::DefocusMethod::Layered, coc_px);
    const int radius_px = int(std::ceil(coc_px / 2)) + 1;
    const std::vector<bool> band = silhouetteBand(in.pinhole, radius_px);
    const Comparison c{bandRmse(eq22, truth, band), bandRmse(flat, truth, band), bandRmse(visible, truth, band),
                       bandRmse(all, truth, band)};
    std::cout << "[ deep fidelity ] " << label << " (max CoC " << coc_px << " px, " << radius_px
              << " px band; RMSE, then less the truth's own noise): (1) eq. 22 flat " << c.eq22.raw << " / "
              << c.eq22.denoised << ", (2) layered flat " << c.layeredFlat.raw << " / " << c.layeredFlat.denoised
              << ", (3) deep hits=visible " << c.deepVisible.raw << " / " << c.deepVisible.denoised
              << ", (4) deep hits=all " << c.deepAll.raw << " / " << c.deepAll.denoised << "\n";
    return c;
}

void expectOcclusionWins(const Comparison& c, const std::string& label)
{
    EXPECT_LE(c.deepAll.denoised, 0.5 * c.eq22.denoised) << label;
    EXPECT_LT(c.layeredFlat.raw, c.eq22.raw) << label;
    EXPECT_LT(c.deepVisible.raw, c.eq22.raw) << label;
}

TEST(DeepFidelity, PotmesilSceneSilhouettes)
{
    const focus::Scene scene = loadSample("potmesil.json");
    const Inputs in = renderInputs(scene, 160, 160);
    // Table 1, f/5.6: focused on the sphere (background and cube blurred behind a sharp edge) and on the
    // background (the sphere and cube blurred over a sharp one).
    for (double focus : {290.0, 980.0}) {
        const std::string label = "potmesil 160 px f/5.6 focus " + std::to_string(int(focus)) + " mm";
        expectOcclusionWins(compare(scene, in, sceneLens(scene, 5.6, focus), 144, label), label);
    }
}

TEST(DeepFidelity, EdgesSceneSilhouettes)
{
    const focus::Scene scene = loadSample("edges.json");
    const Inputs in = renderInputs(scene, 192, 128);
    // f/2 focused on the background plane (the bars blur over it) and on the bars (the plane blurs behind them).
    for (double focus : {3.0, 0.8}) {
        const std::string label = "edges 192x128 f/2 focus " + std::to_string(focus) + " m";
        expectOcclusionWins(compare(scene, in, sceneLens(scene, 2.0, focus), 144, label), label);
    }
}

}  // namespace
