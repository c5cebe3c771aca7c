#include "detail/gaussian_splat.h"

#include <OpenImageIO/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "detail/parallel.h"

namespace focus::detail {

namespace {

constexpr double kPi = 3.14159265358979323846;
/// σ over the local sample spacing s: 0.2 where every pixel holds a sample (s ≤ 1 px; a pixel then keeps its
/// own value to 10⁻⁷ of a neighbour's, which must hold next to highlights thousands of times brighter), rising to
/// 0.7 at s = 2 px and beyond (where the ramps of blurred edges must come back smooth rather than blocky).
double spread(double spacing) { return std::clamp(0.2 + 0.5 * (spacing - 1.0), 0.2, 0.7); }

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
    double cell() const { return cell_; }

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

private:
    int index(int cx, int cy) const { return cy * nx_ + cx; }

    double cell_;
    int x0_, y0_, nx_ = 1, ny_ = 1;
    std::vector<uint32_t> first_, members_;
};

}  // namespace

void gaussianReconstruct(OIIO::ImageBuf& dst, const std::vector<Imath::V2d>& positions,
                         const std::vector<float>& values, int neighbours, OIIO::ROI roi, int nthreads)
{
    const int nch = dst.nchannels();
    // Cells holding about `neighbours` samples on average, so a few rings find them.
    const double density = double(positions.size()) / std::max(1.0, double(roi.npixels()));
    const SampleGrid grid(positions, roi, std::clamp(std::sqrt(neighbours / std::max(density, 1e-6)), 1.0, 64.0));
    const size_t k = size_t(std::max(1, neighbours));
    OIIO::parallel_for(int64_t(roi.ybegin), int64_t(roi.yend), [&](int64_t y64) {
        const int y = int(y64);
        std::vector<std::pair<double, uint32_t>> nearest;  // (d², sample), a max-heap of the k nearest
        std::vector<double> sum(static_cast<size_t>(nch));
        for (int x = roi.xbegin; x < roi.xend; ++x) {
            const Imath::V2d centre(x + 0.5, y + 0.5);
            const int cx = grid.cellX(centre.x), cy = grid.cellY(centre.y);
            nearest.clear();
            auto consider = [&](uint32_t i) {
                const std::pair<double, uint32_t> candidate((positions[i] - centre).length2(), i);
                if (nearest.size() < k) {
                    nearest.push_back(candidate);
                    std::push_heap(nearest.begin(), nearest.end());
                } else if (candidate < nearest.front()) {
                    std::pop_heap(nearest.begin(), nearest.end());
                    nearest.back() = candidate;
                    std::push_heap(nearest.begin(), nearest.end());
                }
            };
            // Ring r of cells around the centre's: any sample past it is at least r cells away.
            for (int r = 0; r <= grid.rings(); ++r) {
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx)
                        if (std::max(std::abs(dx), std::abs(dy)) == r)
                            grid.forCell(cx + dx, cy + dy, consider);
                const double reach = r * grid.cell();
                if (nearest.size() == k && nearest.front().first <= reach * reach)
                    break;
            }
            std::fill(sum.begin(), sum.end(), 0.0);
            double weights = 0.0;
            if (!nearest.empty()) {
                // σ ∝ 1/√ρ, the local spacing, ρ = K/(π r_K²) the density of the K nearest (§3.4.3).
                const double spacing = std::sqrt(kPi * nearest.front().first / double(nearest.size()));
                const double sigma = std::max(spread(spacing) * spacing, 1e-3);
                for (const auto& [d2, i] : nearest) {
                    const double g = std::exp(-d2 / (2.0 * sigma * sigma));
                    weights += g;
                    for (int c = 0; c < nch; ++c)
                        sum[size_t(c)] += g * values[size_t(i) * nch + c];
                }
            }
            float* pixel = static_cast<float*>(dst.pixeladdr(x, y));
            for (int c = 0; c < nch; ++c)
                pixel[c] = weights > 0.0 ? float(sum[size_t(c)] / weights) : 0.0f;
        }
    }, parallelItems(nthreads));
}

}  // namespace focus::detail
