#include "focus/psf_bank.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>

namespace {

/// Test double of the Psf interface: a uniform square of half-width R + 0.5 px, integrated over pixels exactly.
/// It isolates the bank's ladder, normalisation, phases and lookup from any real kernel's quadrature.
class BoxPsf : public focus::Psf {
public:
    explicit BoxPsf(bool quadrantSymmetric = true) : quadrantSymmetric_(quadrantSymmetric) {}

    double intensity(double x, double y, double R) const override
    {
        const double h = R + 0.5;
        return std::abs(x) <= h && std::abs(y) <= h ? 1.0 : 0.0;
    }
    double supportRadius_px(double R) const override { return R + 0.5; }
    bool hasQuadrantSymmetry() const override { return quadrantSymmetric_; }
    bool hasPointSymmetry() const override { return true; }
    void integrateOverPixels(double R, double ox, double oy, focus::PsfTable& table) const override
    {
        ++integrations;
        const double h = R + 0.5;
        table.resize(int(std::ceil(h + 1.0)));  // one ring wider than needed: the bank trims it
        auto overlap = [h](double o, int d) {
            return std::max(0.0, std::min(o + h, d + 0.5) - std::max(o - h, d - 0.5));
        };
        for (int dy = -table.radius; dy <= table.radius; ++dy)
            for (int dx = -table.radius; dx <= table.radius; ++dx)
                table.weights[size_t(dy + table.radius) * table.width() + size_t(dx + table.radius)] =
                    float(overlap(ox, dx) * overlap(oy, dy));
    }

    mutable std::atomic<int> integrations{0};

private:
    bool quadrantSymmetric_;
};

double tableSum(const focus::PsfTable& t) { return std::accumulate(t.weights.begin(), t.weights.end(), 0.0); }

focus::PsfBankOptions withPhases(int phases, double bound = 0.02)
{
    focus::PsfBankOptions options;
    options.subpixelPhases = phases;
    options.maxNeighbourDifference = bound;
    return options;
}

/// Largest L1 between neighbouring levels over every phase, measured independently of the bank.
double largestNeighbourDifference(const focus::PsfBank& bank)
{
    double worst = 0.0;
    const int P = bank.subpixelPhases();
    for (int level = 0; level + 1 < bank.levelCount(); ++level)
        for (int py = 0; py < P; ++py)
            for (int px = 0; px < P; ++px)
                worst = std::max(worst, focus::tableL1Difference(bank.table(level, px, py),
                                                                 bank.table(level + 1, px, py)));
    return worst;
}

focus::Lens testLens()
{
    focus::Lens lens;
    lens.focalLength_mm = 50.0;
    lens.fNumber = 2.8;
    lens.focusDistance_mm = 2000.0;
    return lens;
}

std::shared_ptr<const focus::Psf> realPsf(focus::PsfKind kind)
{
    focus::PsfParams params;
    params.kind = kind;
    std::string error;
    std::shared_ptr<const focus::Psf> psf = focus::makePsf(params, testLens(), 640, &error);
    EXPECT_TRUE(psf) << error;
    return psf;
}

TEST(PsfBank, TableL1DifferenceAlignsTablesAtTheirCentres)
{
    focus::PsfTable impulse, square;
    impulse.resize(0);
    impulse.weights[0] = 1.0f;
    square.resize(1);
    std::fill(square.weights.begin(), square.weights.end(), 1.0f / 9.0f);
    EXPECT_NEAR(focus::tableL1Difference(impulse, square), (1.0 - 1.0 / 9.0) + 8.0 / 9.0, 1e-6);
    EXPECT_NEAR(focus::tableL1Difference(square, impulse), 16.0 / 9.0, 1e-6);
    EXPECT_EQ(focus::tableL1Difference(square, square), 0.0);
}

TEST(PsfBank, LadderSpansTheRangeInAscendingOrder)
{
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 0.0, 12.0, withPhases(1));
    ASSERT_GE(bank.levelCount(), 2);
    EXPECT_EQ(bank.levelRadius_px(0), 0.0);
    EXPECT_EQ(bank.levelRadius_px(bank.levelCount() - 1), 12.0);
    for (int level = 1; level < bank.levelCount(); ++level)
        EXPECT_LT(bank.levelRadius_px(level - 1), bank.levelRadius_px(level));
}

TEST(PsfBank, EveryTableSumsToOne)
{
    // Eq. 24: the intensity distribution is normalised, so each table's weights sum to 1.
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 0.0, 6.0, withPhases(3));
    for (int level = 0; level < bank.levelCount(); ++level)
        for (int py = 0; py < 3; ++py)
            for (int px = 0; px < 3; ++px)
                EXPECT_NEAR(tableSum(bank.table(level, px, py)), 1.0, 1e-6) << "level " << level;
}

TEST(PsfBank, TablesAreTrimmedToTheirSupport)
{
    // The box of radius 2 at offset 0 covers [−2.5, 2.5]: pixels −2…2 exactly, so the extra ring goes.
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 2.0, 2.0, withPhases(1));
    EXPECT_EQ(bank.table(0).radius, 2);
    EXPECT_FLOAT_EQ(bank.table(0).at(2, 2), 1.0f / 25.0f);
}

TEST(PsfBank, MeasuredNeighbourDifferenceIsWithinTheBound)
{
    for (double bound : {0.05, 0.02, 0.01}) {
        const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 0.0, 10.0, withPhases(2, bound));
        EXPECT_LE(bank.measuredNeighbourDifference(), bound);
        EXPECT_DOUBLE_EQ(bank.measuredNeighbourDifference(), largestNeighbourDifference(bank));
    }
}

TEST(PsfBank, DiscNeighbourDifferenceIsWithinTheBound)
{
    const auto bank = focus::PsfBank::build(realPsf(focus::PsfKind::Disc), 0.0, 16.0, withPhases(2));
    EXPECT_LE(bank.measuredNeighbourDifference(), 0.02);
    EXPECT_LE(largestNeighbourDifference(bank), 0.02);
    EXPECT_GT(bank.levelCount(), 2);
}

TEST(PsfBank, LommelNeighbourDifferenceIsWithinTheBound)
{
    const auto bank = focus::PsfBank::build(realPsf(focus::PsfKind::Lommel), 0.0, 3.0, withPhases(1));
    EXPECT_LE(bank.measuredNeighbourDifference(), 0.02);
    EXPECT_LE(largestNeighbourDifference(bank), 0.02);
}

TEST(PsfBank, QuadrantSymmetricKernelIntegratesHalfThePhasesPerAxis)
{
    auto psf = std::make_shared<BoxPsf>(true);
    const auto bank = focus::PsfBank::build(psf, 0.5, 4.0, withPhases(4));
    EXPECT_EQ(psf->integrations.load(), bank.levelCount() * 2 * 2);
}

TEST(PsfBank, KernelWithoutQuadrantSymmetryIntegratesEveryPhase)
{
    auto psf = std::make_shared<BoxPsf>(false);
    const auto bank = focus::PsfBank::build(psf, 0.5, 4.0, withPhases(4));
    EXPECT_EQ(psf->integrations.load(), bank.levelCount() * 4 * 4);
}

TEST(PsfBank, MirroredPhasesEqualDirectIntegration)
{
    // Phase P − 1 − k is stored as the mirror of phase k; it must be the table integrated at its own offset.
    const int P = 4;
    auto mirrored = std::make_shared<BoxPsf>(true);
    auto direct = std::make_shared<BoxPsf>(false);
    const auto a = focus::PsfBank::build(mirrored, 1.3, 3.1, withPhases(P));
    const auto b = focus::PsfBank::build(direct, 1.3, 3.1, withPhases(P));
    ASSERT_EQ(a.levelCount(), b.levelCount());
    for (int level = 0; level < a.levelCount(); ++level)
        for (int py = 0; py < P; ++py)
            for (int px = 0; px < P; ++px) {
                const focus::PsfTable& ta = a.table(level, px, py);
                const focus::PsfTable& tb = b.table(level, px, py);
                ASSERT_EQ(ta.radius, tb.radius);
                for (size_t i = 0; i < ta.weights.size(); ++i)
                    EXPECT_FLOAT_EQ(ta.weights[i], tb.weights[i]) << "level " << level << " phase " << px << "," << py;
            }
}

TEST(PsfBank, PhaseTablesAreCentredOnTheirOffsets)
{
    // Two phases: offsets −0.25 and +0.25 px. A box of radius 0 (half-width 0.5) at −0.25 covers
    // [−0.75, 0.25]: 0.25 of pixel −1 and 0.75 of pixel 0.
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 0.0, 0.0, withPhases(2));
    const focus::PsfTable& t = bank.table(0, 0, 1);
    EXPECT_FLOAT_EQ(t.at(-1, 0), 0.25f * 0.75f);
    EXPECT_FLOAT_EQ(t.at(0, 0), 0.75f * 0.75f);
    EXPECT_FLOAT_EQ(t.at(0, 1), 0.75f * 0.25f);
    EXPECT_FLOAT_EQ(t.at(1, 0), 0.0f);
}

TEST(PsfBank, NearestLookupPicksTheCloserLevel)
{
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 1.0, 8.0, withPhases(1));
    const int level = bank.levelCount() / 2;
    const double lo = bank.levelRadius_px(level), hi = bank.levelRadius_px(level + 1);
    const auto nearLo = bank.lookup(lo + 0.3 * (hi - lo));
    const auto nearHi = bank.lookup(lo + 0.7 * (hi - lo));
    EXPECT_EQ(nearLo[0].table, &bank.table(level));
    EXPECT_EQ(nearHi[0].table, &bank.table(level + 1));
    EXPECT_EQ(nearLo[0].weight, 1.0f);
    EXPECT_EQ(nearLo[1].table, nullptr);
    EXPECT_EQ(nearLo[1].weight, 0.0f);
}

TEST(PsfBank, LinearLookupWeighsTheTwoLevelsAround)
{
    auto options = withPhases(2);
    options.interpolation = focus::TableInterpolation::Linear;
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 1.0, 8.0, options);
    const int level = bank.levelCount() / 3;
    const double lo = bank.levelRadius_px(level), hi = bank.levelRadius_px(level + 1);
    const auto entries = bank.lookup(lo + 0.25 * (hi - lo), 1, 0);
    EXPECT_EQ(entries[0].table, &bank.table(level, 1, 0));
    EXPECT_EQ(entries[1].table, &bank.table(level + 1, 1, 0));
    EXPECT_NEAR(entries[0].weight, 0.75f, 1e-6f);
    EXPECT_NEAR(entries[1].weight, 0.25f, 1e-6f);
}

TEST(PsfBank, LookupOutsideTheLadderUsesItsEnds)
{
    auto options = withPhases(1);
    options.interpolation = focus::TableInterpolation::Linear;
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 2.0, 5.0, options);
    EXPECT_EQ(bank.lookup(0.5)[0].table, &bank.table(0));
    EXPECT_EQ(bank.lookup(0.5)[0].weight, 1.0f);
    EXPECT_EQ(bank.lookup(50.0)[0].table, &bank.table(bank.levelCount() - 1));
    EXPECT_EQ(bank.lookup(50.0)[1].table, nullptr);
}

TEST(PsfBank, EqualRadiiGiveOneLevel)
{
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 3.5, 3.5, withPhases(1));
    EXPECT_EQ(bank.levelCount(), 1);
    EXPECT_EQ(bank.measuredNeighbourDifference(), 0.0);
    EXPECT_GT(bank.memoryBytes(), bank.table(0).weights.size() * sizeof(float));
    EXPECT_GE(bank.buildSeconds(), 0.0);
}

TEST(PsfBank, TablesDoNotDependOnTheThreadCount)
{
    auto one = withPhases(2), four = withPhases(2);
    one.nthreads = 1;
    four.nthreads = 4;
    const auto a = focus::PsfBank::build(realPsf(focus::PsfKind::Disc), 0.0, 9.0, one);
    const auto b = focus::PsfBank::build(realPsf(focus::PsfKind::Disc), 0.0, 9.0, four);
    ASSERT_EQ(a.levelCount(), b.levelCount());
    for (int level = 0; level < a.levelCount(); ++level) {
        EXPECT_EQ(a.levelRadius_px(level), b.levelRadius_px(level));
        EXPECT_EQ(a.table(level, 1, 0).weights, b.table(level, 1, 0).weights);
    }
}

/// Every served radius must find, in a bank built for a few radii, the levels, weights and tables that the
/// whole ladder gives it.
void expectServedLikeTheWholeLadder(const focus::PsfBank& served, const focus::PsfBank& whole,
                                    const std::vector<double>& radii)
{
    for (double r : radii) {
        SCOPED_TRACE(r);
        const focus::PsfBank::Location a = served.locate(r), b = whole.locate(r);
        EXPECT_EQ(served.levelRadius_px(a.level), whole.levelRadius_px(b.level));
        EXPECT_EQ(a.upperWeight, b.upperWeight);
        for (int phase = 0; phase < served.subpixelPhases(); ++phase) {
            EXPECT_EQ(served.table(a.level, phase, 0).weights, whole.table(b.level, phase, 0).weights);
            if (a.upperWeight > 0.0f) {
                EXPECT_EQ(served.table(a.level + 1, phase, 0).weights, whole.table(b.level + 1, phase, 0).weights);
            }
        }
    }
}

TEST(PsfBank, ServedRadiiGetTheWholeLaddersTables)
{
    const std::vector<double> radii{0.0, 0.37, 2.5, 2.5004, 7.9, 11.0};
    focus::CocRadiusSet set(11.0);
    for (double r : radii)
        set.insert(-r);  // in front of focus: the radius's size is what is served
    for (auto interpolation : {focus::TableInterpolation::Nearest, focus::TableInterpolation::Linear}) {
        auto options = withPhases(2);
        options.interpolation = interpolation;
        const auto psf = realPsf(focus::PsfKind::Lommel);
        const auto whole = focus::PsfBank::build(psf, 0.0, 11.0, options);
        const auto served = focus::PsfBank::build(psf, 0.0, 11.0, options, &set);
        expectServedLikeTheWholeLadder(served, whole, radii);
        EXPECT_LT(served.levelCount(), whole.levelCount() / 4);
        EXPECT_LE(served.measuredNeighbourDifference(), 0.02);
    }
}

TEST(PsfBank, ServedBankIntegratesOnlyTheIntervalsAroundItsRadii)
{
    focus::CocRadiusSet set(8.0);
    set.insert(5.0);
    auto psf = std::make_shared<BoxPsf>();
    const auto bank = focus::PsfBank::build(psf, 1.0, 8.0, withPhases(1), &set);
    EXPECT_EQ(psf->integrations.load(), bank.levelCount());
    EXPECT_LE(bank.levelCount(), 6);  // two seed rungs and the bisections between them
    EXPECT_LE(bank.levelRadius_px(0), 5.0);
    EXPECT_GE(bank.levelRadius_px(bank.levelCount() - 1), 5.0);
}

TEST(PsfBank, ServedRadiiBeyondTheRangeTakeTheEndLevels)
{
    focus::CocRadiusSet set(20.0);
    set.insert(0.5);
    set.insert(20.0);
    const auto whole = focus::PsfBank::build(std::make_shared<BoxPsf>(), 2.0, 5.0, withPhases(1));
    const auto served = focus::PsfBank::build(std::make_shared<BoxPsf>(), 2.0, 5.0, withPhases(1), &set);
    expectServedLikeTheWholeLadder(served, whole, {0.5, 20.0});
    EXPECT_EQ(served.levelRadius_px(0), 2.0);
    EXPECT_EQ(served.levelRadius_px(served.levelCount() - 1), 5.0);
}

TEST(PsfBank, EmptyServedSetKeepsOneLevel)
{
    const focus::CocRadiusSet none(5.0);
    const auto bank = focus::PsfBank::build(std::make_shared<BoxPsf>(), 1.0, 5.0, withPhases(1), &none);
    EXPECT_EQ(bank.levelCount(), 1);
    EXPECT_EQ(bank.lookup(3.0)[0].table, &bank.table(0));
}

}  // namespace
