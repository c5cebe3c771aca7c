// The layered defocus's level assignment, which runs over stretches of fragments rather than over slabs (one slab
// may hold nearly every fragment): each fragment gets the level and weight its bank gives its radius, and each
// slab the widest table of the highest level any of its stretches uses — also when that lies in its last stretch.
#include "defocus/layer_composite.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "defocus/sample_levels.h"
#include "focus/psf.h"

namespace {

constexpr size_t kFragments = 200000;  // several stretches

std::shared_ptr<const focus::Psf> discPsf()
{
    focus::Lens lens;
    lens.focalLength_mm = 50.0, lens.fNumber = 2.8, lens.focusDistance_mm = 2000.0;
    std::string error;
    std::shared_ptr<const focus::Psf> psf = focus::makePsf(focus::PsfParams{}, lens, 640, &error);
    EXPECT_TRUE(psf) << error;
    return psf;
}

/// Slab 0: kFragments samples' fragments, |radius| rising to 12 px at the last, every third in front of focus;
/// slab 1: a few fills of 2 px and none of its own.
focus::detail::FragmentField rampField()
{
    focus::detail::FragmentField field;
    field.slabs.resize(2);
    focus::detail::FragmentRows& own = field.slabs[0].own;
    own.x.resize(kFragments), own.radius_px.resize(kFragments);
    for (size_t f = 0; f < kFragments; ++f) {
        own.x[f] = int32_t(f);
        own.radius_px[f] = float((f % 3 == 0 ? -1.0 : 1.0) * (0.5 + 11.5 * double(f) / double(kFragments - 1)));
    }
    focus::detail::FragmentRows& fills = field.slabs[1].fills;
    fills.x.assign(5, 0), fills.radius_px.assign(5, 2.0f);
    return field;
}

void expectBanksLevels(focus::TableInterpolation interpolation, int nthreads)
{
    focus::PsfBankOptions options;
    options.interpolation = interpolation;
    const focus::PsfBank bank = focus::PsfBank::build(discPsf(), 0.0, 12.0, options);
    ASSERT_EQ(bank.interpolation(), interpolation);
    focus::detail::FragmentField field = rampField(), before = rampField();
    const std::vector<focus::detail::ChannelGroup> groups{{{0}, &bank}};
    focus::detail::assignFragmentLevels(field, groups, nthreads);
    for (size_t s = 0; s < field.slabs.size(); ++s) {
        int highest = 0;
        for (size_t k = 0; k < 2; ++k) {
            const focus::detail::FragmentRows& part = *field.slabs[s].parts()[k];
            const auto& radius = before.slabs[s].parts()[k]->radius_px;
            EXPECT_TRUE(part.radius_px.empty()) << "the radii are released once the levels hold them";
            EXPECT_EQ(part.upperWeights.empty(), interpolation == focus::TableInterpolation::Nearest || part.size() == 0);
            for (size_t f = 0; f < part.size(); ++f) {
                const focus::PsfBank::Location at = bank.locate(std::abs(radius[f]));
                ASSERT_EQ(part.level(f, 0, 1).level, at.level) << "slab " << s << " fragment " << f;
                ASSERT_EQ(part.level(f, 0, 1).upperWeight, at.upperWeight) << "slab " << s << " fragment " << f;
                ASSERT_EQ(part.inFront[f] != 0, radius[f] < 0.0f);
                highest = std::max(highest, at.level + (at.upperWeight > 0.0f ? 1 : 0));
            }
        }
        EXPECT_EQ(field.slabs[s].maxTableRadius, focus::detail::largestTableRadius(bank, highest)) << "slab " << s;
    }
    EXPECT_GT(field.slabs[0].maxTableRadius, field.slabs[1].maxTableRadius)
        << "slab 0's widest table is that of its last stretch";
}

TEST(LayerComposite, EveryStretchGetsItsBanksLevelsNearest)
{
    for (int nthreads : {1, 2})
        expectBanksLevels(focus::TableInterpolation::Nearest, nthreads);
}

TEST(LayerComposite, EveryStretchGetsItsBanksLevelsLinear)
{
    for (int nthreads : {1, 2})
        expectBanksLevels(focus::TableInterpolation::Linear, nthreads);
}

}  // namespace
