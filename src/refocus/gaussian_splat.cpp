#include "refocus/gaussian_splat.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <utility>

#include "util/parallel.h"

namespace focus::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// σ over the local sample spacing s: 0.2 where every pixel holds a sample (s ≤ 1 px; a pixel then keeps its
/// own value to 10⁻⁷ of a neighbour's, which must hold next to highlights thousands of times brighter), rising to
/// 0.7 at s = 2 px and beyond (where the ramps of blurred edges must come back smooth rather than blocky).
double spread(double spacing) { return std::clamp(0.2 + 0.5 * (spacing - 1.0), 0.2, 0.7); }

/// From this spacing of the K nearest on (about one sample in two pixels or fewer), a pixel is rebuilt by the
/// quadratic fit: a Gaussian mean of samples that sparse is a blur of the image by the Gaussian itself (at
/// ρ = 4ξ², σ = 0.7 spacings attenuates content at ξ by e^(−π²·0.49/2) ≈ 0.09).
constexpr double kSparseSpacing_px = 1.5;
/// The fit's Gaussian σ over the spacing of its 2K nearest samples.
constexpr double kFitSpread = 0.7;

/// The share of a disc of radius r on its centre's side of a line d ≥ 0 from the centre.
double insideLine(double d, double r)
{
    if (d >= r)
        return 1.0;
    return 1.0 - (r * r * std::acos(d / r) - d * std::sqrt(r * r - d * d)) / (kPi * r * r);
}

/// The local sample spacing 1/√ρ from the k nearest, ρ = k / A, A the area of their disc (radius r_k) within roi
/// (§3.4.3; the four edges' shares multiplied): beside the image's edge the disc's outer part holds no samples,
/// which would read as a sparser image and blur the pixels of the border. `nearest` sorted by distance.
double spacingOf(const std::vector<std::pair<double, uint32_t>>& nearest, size_t k, const Imath::V2d& centre,
                 const OIIO::ROI& roi)
{
    const double r2 = nearest[k - 1].first, r = std::sqrt(r2);
    const double share = insideLine(centre.x - roi.xbegin, r) * insideLine(roi.xend - centre.x, r)
                         * insideLine(centre.y - roi.ybegin, r) * insideLine(roi.yend - centre.y, r);
    return std::sqrt(kPi * r2 * share / double(k));
}

/// The samples binned in square cells, for the nearest-neighbour search.
class SampleGrid {
public:
    SampleGrid(const std::vector<Imath::V2d>& positions, const OIIO::ROI& roi, double cell)
        : cell_(cell), x0_(roi.xbegin), y0_(roi.ybegin)
    {
        nx_ = std::max(1, int(std::ceil(roi.width() / cell)));
        ny_ = std::max(1, int(std::ceil(roi.height() / cell)));
        first_.assign(size_t(nx_) * ny_ + 1, 0);
        std::vector<int> cellOf(positions.size());
        for (size_t i = 0; i < positions.size(); ++i) {
            cellOf[i] = index(cellX(positions[i].x), cellY(positions[i].y));
            ++first_[size_t(cellOf[i]) + 1];
        }
        for (size_t c = 1; c < first_.size(); ++c)
            first_[c] += first_[c - 1];
        members_.resize(positions.size());
        std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
        for (size_t i = 0; i < positions.size(); ++i)
            members_[fill[size_t(cellOf[i])]++] = uint32_t(i);
    }

    int cellX(double x) const { return std::clamp(int(std::floor((x - x0_) / cell_)), 0, nx_ - 1); }
    int cellY(double y) const { return std::clamp(int(std::floor((y - y0_) / cell_)), 0, ny_ - 1); }
    int rings() const { return std::max(nx_, ny_); }

    /// Calls f(sample) for every sample of cell (cx, cy), nothing outside the grid.
    template <class F>
    void forCell(int cx, int cy, F&& f) const
    {
        if (cx < 0 || cy < 0 || cx >= nx_ || cy >= ny_)
            return;
        const int c = index(cx, cy);
        for (uint32_t m = first_[size_t(c)]; m < first_[size_t(c) + 1]; ++m)
            f(members_[m]);
    }

    /// nearest ← the `count` samples nearest `centre` (fewer if there are not so many), as (d², sample) sorted by
    /// distance, ties by sample.
    void nearest(const std::vector<Imath::V2d>& positions, const Imath::V2d& centre, size_t count,
                 std::vector<std::pair<double, uint32_t>>& nearest) const
    {
        nearest.clear();  // kept sorted: at most a few dozen, where insertion beats a heap
        auto consider = [&](uint32_t i) {
            const std::pair<double, uint32_t> candidate((positions[i] - centre).length2(), i);
            if (nearest.size() == count && !(candidate < nearest.back()))
                return;
            if (nearest.size() < count)
                nearest.push_back(candidate);
            size_t slot = nearest.size() - 1;
            for (; slot > 0 && candidate < nearest[slot - 1]; --slot)
                nearest[slot] = nearest[slot - 1];
            nearest[slot] = candidate;
        };
        // Ring r of cells around the centre's: any sample past it is at least r cells away.
        const int cx = cellX(centre.x), cy = cellY(centre.y);
        for (int r = 0; r <= rings(); ++r) {
            for (int dy = -r; dy <= r; ++dy) {
                const bool edgeRow = std::abs(dy) == r;
                for (int dx = -r; dx <= r; dx += edgeRow ? 1 : 2 * r)
                    forCell(cx + dx, cy + dy, consider);
                if (r == 0)
                    break;
            }
            // Strictly inside: a sample as far as the reach, in a ring not yet scanned, would tie and win by its
            // index, so the `count` nearest are the first `count` of any larger count's.
            const double reach = r * cell_;
            if (nearest.size() == count && nearest.back().first < reach * reach)
                break;
        }
    }

private:
    int index(int cx, int cy) const { return cy * nx_ + cx; }

    double cell_;
    int x0_, y0_, nx_ = 1, ny_ = 1;
    std::vector<uint32_t> first_, members_;
};

/// The weights h_i of a Gaussian-weighted least-squares quadratic about `centre` evaluated there (the local
/// polynomial regression's equivalent kernel: Σ h_i v_i is the fitted quadratic's constant term, and it
/// reproduces every quadratic exactly, where a Gaussian mean is biased by σ²/2·∇²). False where the samples do
/// not determine a quadratic (too few, or nearly on one conic), for the Gaussian mean to take over.
bool quadraticWeights(const std::vector<std::pair<double, uint32_t>>& nearest, const std::vector<Imath::V2d>& positions,
                      const Imath::V2d& centre, double spacing, std::vector<double>& h)
{
    constexpr int kTerms = 6;
    const double sigma = kFitSpread * spacing;
    double normal[kTerms][kTerms] = {};
    auto basis = [&](uint32_t i, double f[kTerms]) {
        const double dx = (positions[i].x - centre.x) / spacing, dy = (positions[i].y - centre.y) / spacing;
        f[0] = 1.0, f[1] = dx, f[2] = dy, f[3] = dx * dx, f[4] = dx * dy, f[5] = dy * dy;
    };
    h.resize(nearest.size());
    for (size_t s = 0; s < nearest.size(); ++s) {
        h[s] = std::exp(-nearest[s].first / (2.0 * sigma * sigma));
        double f[kTerms];
        basis(nearest[s].second, f);
        for (int r = 0; r < kTerms; ++r)
            for (int c = 0; c <= r; ++c)
                normal[r][c] += h[s] * f[r] * f[c];
    }
    // Cholesky, normal = L·Lᵀ in place (lower triangle); a pivot under 10⁻⁸ of the weights' sum: singular.
    const double smallest = 1e-8 * normal[0][0];
    for (int c = 0; c < kTerms; ++c) {
        for (int k = 0; k < c; ++k)
            normal[c][c] -= normal[c][k] * normal[c][k];
        if (!(normal[c][c] > smallest))
            return false;
        normal[c][c] = std::sqrt(normal[c][c]);
        for (int r = c + 1; r < kTerms; ++r) {
            for (int k = 0; k < c; ++k)
                normal[r][c] -= normal[r][k] * normal[c][k];
            normal[r][c] /= normal[c][c];
        }
    }
    // w = normal⁻¹·e₀ (forward, then back substitution); h_i = g_i·(w·f_i).
    double w[kTerms] = {1.0 / normal[0][0]};
    for (int r = 1; r < kTerms; ++r) {
        double sum = 0.0;
        for (int k = 0; k < r; ++k)
            sum -= normal[r][k] * w[k];
        w[r] = sum / normal[r][r];
    }
    for (int r = kTerms - 1; r >= 0; --r) {
        for (int k = r + 1; k < kTerms; ++k)
            w[r] -= normal[k][r] * w[k];
        w[r] /= normal[r][r];
    }
    for (size_t s = 0; s < nearest.size(); ++s) {
        double f[kTerms];
        basis(nearest[s].second, f);
        double dot = 0.0;
        for (int r = 0; r < kTerms; ++r)
            dot += w[r] * f[r];
        h[s] *= dot;
    }
    return true;
}

/// pixel[c] ← Σ h_i v_ic, within the range of the samples' v_c: a quadratic's overshoot beside an edge the samples
/// straddle (a ring, or a negative value) stays inside what they saw.
void fitted(const std::vector<std::pair<double, uint32_t>>& nearest, const std::vector<double>& h,
            const std::vector<float>& values, int nch, float* pixel)
{
    for (int c = 0; c < nch; ++c) {
        double sum = 0.0;
        float low = values[size_t(nearest[0].second) * nch + c], high = low;
        for (size_t s = 0; s < nearest.size(); ++s) {
            const float v = values[size_t(nearest[s].second) * nch + c];
            sum += h[s] * v;
            low = std::min(low, v), high = std::max(high, v);
        }
        pixel[c] = std::clamp(float(sum), low, high);
    }
}

/// pixel ← Σ g·v / Σ g over the k nearest, g = exp(−d²/2σ²), σ = spread(spacing)·spacing.
void gaussianMean(const std::vector<std::pair<double, uint32_t>>& nearest, size_t k, double spacing,
                  const std::vector<float>& values, int nch, double* sum, float* pixel)
{
    const double sigma = std::max(spread(spacing) * spacing, 1e-3);
    std::fill(sum, sum + nch, 0.0);
    double weights = 0.0;
    for (size_t s = 0; s < k; ++s) {
        const double g = std::exp(-nearest[s].first / (2.0 * sigma * sigma));
        weights += g;
        for (int c = 0; c < nch; ++c)
            sum[c] += g * values[size_t(nearest[s].second) * nch + c];
    }
    for (int c = 0; c < nch; ++c)
        pixel[c] = float(sum[c] / weights);
}

}  // namespace

struct ScatteredSamples::Grid : SampleGrid {
    using SampleGrid::SampleGrid;
};

ScatteredSamples::ScatteredSamples(const std::vector<Imath::V2d>& positions, const std::vector<float>& values, int nch,
                                   int neighbours, const OIIO::ROI& roi)
    : positions_(positions), values_(values), nch_(nch), k_(size_t(std::max(1, neighbours))), roi_(roi)
{
    // Cells holding about a quarter of `neighbours` samples on average: the rings a search scans reach past its
    // K-th nearest by less than with cells of K (≈ 4r² scanned, not 9r²): a 960 × 540 image, half its pixels
    // sampled, half a quarter of them, rebuilt on one thread in 0.25 s against 0.32 s.
    const double density = double(positions.size()) / std::max(1.0, double(roi.npixels()));
    const double cell = 0.5 * std::sqrt(double(k_) / std::max(density, 1e-6));
    grid_ = std::make_unique<Grid>(positions, roi, std::clamp(cell, 1.0, 64.0));
}

ScatteredSamples::~ScatteredSamples() = default;

void ScatteredSamples::rebuild(int x, int y, float* pixel, Scratch& scratch) const
{
    const Imath::V2d centre(x + 0.5, y + 0.5);
    // Beside a pixel the fit rebuilt, the 2K nearest are searched at once and the K nearest are their first K:
    // sparse pixels come in regions, and their second search was a fifth of the whole (a 960 × 540 image, half
    // its pixels sampled, half a quarter of them: 0.50 s on one thread, now 0.39 s).
    std::vector<std::pair<double, uint32_t>>& wider = scratch.wider;
    const bool searchedWider = scratch.fitted;
    if (searchedWider) {
        grid_->nearest(positions_, centre, 2 * k_, wider);
        scratch.nearest.assign(wider.begin(), wider.begin() + std::ptrdiff_t(std::min(k_, wider.size())));
    }
    else
        grid_->nearest(positions_, centre, k_, scratch.nearest);
    scratch.fitted = false;
    if (scratch.nearest.empty()) {
        std::fill(pixel, pixel + nch_, 0.0f);
        return;
    }
    const size_t k = std::min(k_, scratch.nearest.size());
    const double spacing = spacingOf(scratch.nearest, k, centre, roi_);
    if (k == k_ && spacing >= kSparseSpacing_px) {
        if (!searchedWider)
            grid_->nearest(positions_, centre, 2 * k_, wider);
        if (quadraticWeights(wider, positions_, centre, spacingOf(wider, wider.size(), centre, roi_), scratch.h)) {
            fitted(wider, scratch.h, values_, nch_, pixel);
            scratch.fitted = true;
            return;
        }
    }
    scratch.sum.resize(size_t(nch_));
    gaussianMean(scratch.nearest, k, spacing, values_, nch_, scratch.sum.data(), pixel);
}

void gaussianReconstruct(OIIO::ImageBuf& dst, const std::vector<Imath::V2d>& positions,
                         const std::vector<float>& values, int neighbours, OIIO::ROI roi, int nthreads)
{
    const ScatteredSamples samples(positions, values, dst.nchannels(), neighbours, roi);
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y) {
        ScatteredSamples::Scratch scratch;
        for (int x = roi.xbegin; x < roi.xend; ++x)
            samples.rebuild(x, int(y), static_cast<float*>(dst.pixeladdr(x, int(y))), scratch);
    }, parallelItems(nthreads));
}

}  // namespace focus::detail
