// The post-process refocus against its ground truth: the thin-lens render of the same scene (issue #3).
// A flat image cannot know what its foreground hides, so the error concentrates in a band around silhouettes;
// that band is what occlusion-aware (deep) refocusing has to improve.
#include "focus/defocus.h"
#include "focus/render.h"
#include "focus/scene.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <iostream>

#include "test_support.h"

using focus::test::potmesilLens;

namespace {

constexpr int kSize_px = 128;

/// Pixels within `radius_px` of a change of surface id: where visibility matters.
std::vector<bool> silhouetteBand(const OIIO::ImageBuf& pinhole, int idChannel, int radius_px)
{
    const int w = pinhole.spec().width, h = pinhole.spec().height;
    std::vector<bool> edge(size_t(w) * h, false), band(size_t(w) * h, false);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x + 1 < w; ++x) {
            const float id = pinhole.getchannel(x, y, 0, idChannel);
            if (id != pinhole.getchannel(x + 1, y, 0, idChannel) || (y + 1 < h && id != pinhole.getchannel(x, y + 1, 0, idChannel)))
                edge[size_t(y) * w + x] = true;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (edge[size_t(y) * w + x])
                for (int dy = -radius_px; dy <= radius_px; ++dy)
                    for (int dx = -radius_px; dx <= radius_px; ++dx)
                        if (x + dx >= 0 && x + dx < w && y + dy >= 0 && y + dy < h)
                            band[size_t(y + dy) * w + x + dx] = true;
    return band;
}

struct BandedRmse {
    double inside = 0.0, band = 0.0;
};

BandedRmse rmseRgb(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const std::vector<bool>& band)
{
    double sum[2] = {0, 0};
    long long count[2] = {0, 0};
    const int w = a.spec().width, h = a.spec().height;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int k = band[size_t(y) * w + x] ? 1 : 0;
            for (int c = 0; c < 3; ++c) {
                const double d = a.getchannel(x, y, 0, c) - b.getchannel(x, y, 0, c);
                sum[k] += d * d;
            }
            count[k] += 3;
        }
    return {std::sqrt(sum[0] / std::max(1LL, count[0])), std::sqrt(sum[1] / std::max(1LL, count[1]))};
}

TEST(Fidelity, DefocusOfPinholeMatchesThinLensAwayFromSilhouettes)
{
    focus::Scene scene;
    std::string why;
    ASSERT_TRUE(focus::loadScene(std::string(FOCUS_SOURCE_DIR) + "/samples/potmesil.json", scene, &why)) << why;
    focus::PinholeOptions pin;
    pin.width = pin.height = kSize_px;
    pin.supersample = 4;
    OIIO::ImageBuf pinhole;
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, pin)) << pinhole.geterror();
    const int idChannel = pinhole.spec().channelindex("id");
    ASSERT_GE(idChannel, 0);

    // Table 1 rows 12c and 12d: focused on the cube and on the sphere at f/5.6.
    for (double focus_mm : {550.0, 290.0}) {
        const focus::Lens lens = potmesilLens(5.6, focus_mm);
        focus::ThinLensOptions tl;
        tl.width = tl.height = kSize_px;
        tl.samplesPerPixel = 144;
        OIIO::ImageBuf truth, refocused;
        ASSERT_TRUE(focus::renderThinLens(truth, scene, lens, tl)) << truth.geterror();
        focus::DefocusStats stats;
        focus::DefocusOptions opt;
        opt.stats = &stats;
        ASSERT_TRUE(focus::defocus(refocused, pinhole, lens, opt)) << refocused.geterror();

        const int radius_px = int(std::ceil(stats.maxCocDiameter_px / 2)) + 1;
        const BandedRmse e = rmseRgb(refocused, truth, silhouetteBand(pinhole, idChannel, radius_px));
        std::cout << "[ fidelity ] potmesil " << kSize_px << "px f/5.6 focus " << focus_mm << " mm: RMSE inside "
                  << e.inside << ", in a " << radius_px << " px band around silhouettes " << e.band << "\n";
        RecordProperty("rmse_inside_" + std::to_string(int(focus_mm)), std::to_string(e.inside));
        RecordProperty("rmse_band_" + std::to_string(int(focus_mm)), std::to_string(e.band));
        // Measured at 128 px, 4×4-supersampled pinhole, 144 spp reference: inside 0.0028–0.0041, band 0.016–0.017.
        EXPECT_LT(e.inside, 0.008) << "focus " << focus_mm;
        // Away from silhouettes the flat method is exact up to noise; at them it is not (the deep issue's target).
        EXPECT_GT(e.band, e.inside) << "focus " << focus_mm;
    }
}

// Wide blur on coarse cells (DefocusOptions::coarsestCell_px) against the same thin-lens truth as on the output's
// own pixels: jumps at 640×360 through a 55 mm f/1 focused at 0.5 m, the wall's CoC radius ≈ 60 px, so that its
// slabs merge their fills on cells of 2 px and convolve on them.
TEST(Fidelity, AWideBlurOnCellsIsAsCloseToTheThinLensAsOnPixels)
{
    const focus::Scene scene = focus::test::loadSample("jumps.json");
    focus::PinholeOptions pin;
    pin.width = 640, pin.height = 360;
    OIIO::ImageBuf pinhole, truth;
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, pin)) << pinhole.geterror();
    const focus::Lens lens = focus::test::sceneLens(scene, 1.0, 0.5);
    focus::ThinLensOptions tl;
    tl.width = pin.width, tl.height = pin.height;
    tl.samplesPerPixel = 128;
    ASSERT_TRUE(focus::renderThinLens(truth, scene, lens, tl)) << truth.geterror();
    const std::vector<bool> none(size_t(pin.width) * size_t(pin.height), false);
    double rmse[2];
    focus::DefocusStats stats[2];
    for (int i = 0; i < 2; ++i) {
        focus::DefocusOptions opt;
        opt.coarsestCell_px = i == 0 ? 1 : 16;
        opt.stats = &stats[i];
        OIIO::ImageBuf refocused;
        ASSERT_TRUE(focus::defocus(refocused, pinhole, lens, opt)) << refocused.geterror();
        rmse[i] = rmseRgb(refocused, truth, none).inside;
    }
    std::cout << "[ fidelity ] jumps 640x360 f/1 focus 0.5 m (max CoC " << stats[1].maxCocDiameter_px
              << " px): RMSE on pixels " << rmse[0] << " (" << stats[0].filledFragments << " fills), on cells "
              << rmse[1] << " (" << stats[1].filledFragments << " fills)\n";
    EXPECT_LT(stats[1].filledFragments, stats[0].filledFragments);  // the cells were used
    EXPECT_LT(rmse[1], 1.01 * rmse[0]);
}

}  // namespace

// samples/jumps.json: posts and balls from 0.7 m to 4 m before a wall at 14 m — depth jumps of up to 20× at every
// silhouette, where each slab's spread coverage has to meet the next one's exactly.
TEST(Fidelity, OpaqueInputStaysOpaqueAcrossLargeDepthJumps)
{
    const focus::Scene scene = focus::test::loadSample("jumps.json");
    focus::PinholeOptions pin;
    pin.supersample = 3;  // anti-aliased silhouettes: the edge pixels are split into near over far
    OIIO::ImageBuf pinhole;
    ASSERT_TRUE(focus::renderPinhole(pinhole, scene, pin)) << pinhole.geterror();
    const int alpha = pinhole.spec().alpha_channel;
    ASSERT_GE(alpha, 0);

    // In the middle, at the wall (the posts blurred before it), and at 0.3 m through an 85 mm f/1 (CoC ≈ 180 px).
    focus::Lens closeUp = focus::test::sceneLens(scene, 1.0, 0.3);
    closeUp.focalLength_mm = 85;
    const focus::Lens lenses[] = {focus::test::sceneLens(scene, 1.4, 2.5), focus::test::sceneLens(scene, 2.0, 14.0),
                                  closeUp};
    for (const focus::Lens& lens : lenses)
        for (focus::DefocusMethod method : {focus::DefocusMethod::Fft, focus::DefocusMethod::Layered})
            for (focus::PsfKind kind : {focus::PsfKind::Disc, focus::PsfKind::Lommel, focus::PsfKind::Gaussian,
                                        focus::PsfKind::Blades, focus::PsfKind::Airy}) {
                focus::DefocusOptions opt;
                opt.method = method;
                opt.psf.kind = kind;
                focus::DefocusStats stats;
                opt.stats = &stats;
                OIIO::ImageBuf refocused;
                ASSERT_TRUE(focus::defocus(refocused, pinhole, lens, opt)) << refocused.geterror();
                const auto range = OIIO::ImageBufAlgo::computePixelStats(refocused);
                SCOPED_TRACE(std::string(focus::psfKindName(kind)) + (method == focus::DefocusMethod::Fft ? " fft" : " layered")
                             + " f/" + std::to_string(lens.fNumber) + " at " + std::to_string(lens.focusDistance_mm)
                             + " mm, max CoC " + std::to_string(stats.maxCocDiameter_px) + " px");
                EXPECT_GE(range.min[size_t(alpha)], 0.995f);
                EXPECT_LE(range.max[size_t(alpha)], 1.0f + 1e-6f);
            }

    // Colour against the thin-lens render: the layered refocus beats eq. 22 at the silhouettes and matches it away
    // from them, where both are exact up to the render's noise.
    for (size_t i = 0; i < 2; ++i) {
        focus::ThinLensOptions tl;
        tl.samplesPerPixel = 64;
        OIIO::ImageBuf truth, layered, flat;
        ASSERT_TRUE(focus::renderThinLens(truth, scene, lenses[i], tl)) << truth.geterror();
        focus::DefocusOptions opt;
        focus::DefocusStats stats;
        opt.stats = &stats;
        ASSERT_TRUE(focus::defocus(layered, pinhole, lenses[i], opt)) << layered.geterror();
        opt.method = focus::DefocusMethod::Potmesil;
        ASSERT_TRUE(focus::defocus(flat, pinhole, lenses[i], opt)) << flat.geterror();
        const int radius_px = int(std::ceil(stats.maxCocDiameter_px / 2)) + 1;
        const BandedRmse e = rmseRgb(layered, truth, silhouetteBand(pinhole, pinhole.spec().channelindex("id"), radius_px));
        const BandedRmse eq22 = rmseRgb(flat, truth, silhouetteBand(pinhole, pinhole.spec().channelindex("id"), radius_px));
        std::cout << "[ fidelity ] jumps f/" << lenses[i].fNumber << " focus " << lenses[i].focusDistance_mm
                  << " mm (max CoC " << stats.maxCocDiameter_px << " px): RMSE layered inside " << e.inside << ", band "
                  << e.band << "; eq. 22 inside " << eq22.inside << ", band " << eq22.band << "\n";
        EXPECT_LT(e.band, eq22.band);
        EXPECT_LT(e.inside, 1.05 * eq22.inside);
    }
}
