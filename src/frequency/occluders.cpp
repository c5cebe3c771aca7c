#include "frequency/occluders.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {

namespace {

/// The pixel one step beyond (x, y) away from (fromX, fromY) when it is in the image and in (x, y)'s layer
/// (past the anti-aliased pixels of the edge), else (x, y) itself.
std::pair<int, int> beyond(const VisibleSurfaces& s, int x, int y, int fromX, int fromY)
{
    const int bx = 2 * x - fromX, by = 2 * y - fromY;
    if (bx < 0 || by < 0 || bx >= s.colour.width || by >= s.colour.height)
        return {x, y};
    return sameLayer(s.coc_px[s.index(bx, by)], s.coc_px[s.index(x, y)]) ? std::make_pair(bx, by)
                                                                           : std::make_pair(x, y);
}

}  // namespace

ConeCoverage::ConeCoverage(const VisibleSurfaces& s, int x, int y, double coc_px, int footprint_px)
    : radius_(0.5 * std::abs(coc_px) + 0.5)
{
    const int extent = int(std::ceil(radius_ + std::sqrt(2.0) * footprint_px)) + 1;
    x0_ = std::max(0, x - extent), y0_ = std::max(0, y - extent);
    width_ = std::max(0, std::min(s.colour.width, x + extent + 1) - x0_);
    height_ = std::max(0, std::min(s.colour.height, y + extent + 1) - y0_);
    prefix_.assign(size_t(width_ + 1) * height_, 0);
    for (int j = 0; j < height_; ++j) {
        int* row = &prefix_[size_t(j) * (width_ + 1)];
        for (int i = 0; i < width_; ++i)
            row[i + 1] = row[i] + (sameLayer(s.coc_px[s.index(x0_ + i, y0_ + j)], coc_px) ? 1 : 0);
    }
}

long long ConeCoverage::within(int px, int py, double r) const
{
    if (r < 0.0)
        return 0;
    const double r2 = r * r;
    const int rows = int(std::floor(r));
    long long count = 0;
    for (int dy = -rows; dy <= rows; ++dy) {
        const int j = py + dy - y0_;
        if (j < 0 || j >= height_)
            continue;
        // The widest |dx| with dx² + dy² ≤ r², the square root's rounding corrected in integers.
        int w = int(std::sqrt(std::max(0.0, r2 - double(dy) * dy)));
        while (double(w + 1) * (w + 1) + double(dy) * dy <= r2)
            ++w;
        while (w >= 0 && double(w) * w + double(dy) * dy > r2)
            --w;
        const int a = std::max(px - w - x0_, 0), b = std::min(px + w - x0_, width_ - 1);
        if (w >= 0 && a <= b)
            count += prefix_[size_t(j) * (width_ + 1) + size_t(b) + 1] - prefix_[size_t(j) * (width_ + 1) + size_t(a)];
    }
    return count;
}

double ConeCoverage::stepVariance(int px, int py, double reach_px) const
{
    const double area = M_PI * radius_ * radius_;
    const double low = std::min(1.0, within(px, py, radius_ - reach_px) / area);
    const double high = std::min(1.0, within(px, py, radius_ + reach_px) / area);
    if (low <= 0.5 && high >= 0.5)
        return 0.25;
    return std::max(low * (1.0 - low), high * (1.0 - high));
}

OcclusionBuffer::OcclusionBuffer(const VisibleSurfaces& surfaces)
{
    const int w = surfaces.colour.width, h = surfaces.colour.height;
    tilesX_ = (w + kTile_px - 1) / kTile_px;
    tilesY_ = (h + kTile_px - 1) / kTile_px;
    tiles_.resize(size_t(tilesX_) * tilesY_);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (const auto& [nx, ny] : {std::make_pair(x + 1, y), std::make_pair(x, y + 1)}) {
                if (nx >= w || ny >= h || sameLayer(surfaces.coc_px[surfaces.index(x, y)],
                                                    surfaces.coc_px[surfaces.index(nx, ny)]))
                    continue;
                if (surfaces.depth[surfaces.index(x, y)] < surfaces.depth[surfaces.index(nx, ny)])
                    add(surfaces, x, y, nx, ny);
                else
                    add(surfaces, nx, ny, x, y);
            }
}

void OcclusionBuffer::add(const VisibleSurfaces& surfaces, int nearX, int nearY, int farX, int farY)
{
    const auto [ax, ay] = beyond(surfaces, nearX, nearY, farX, farY);
    const auto [bx, by] = beyond(surfaces, farX, farY, nearX, nearY);
    double contrast = 0.0;
    for (int c = 0; c < surfaces.colour.channels; ++c) {
        const double step = surfaces.colour.at(ax, ay, c) - surfaces.colour.at(bx, by, c);
        contrast += step * step / surfaces.colour.channels;
    }
    const size_t near = surfaces.index(nearX, nearY);
    std::vector<int>& tile = tiles_[size_t(nearY / kTile_px) * tilesX_ + nearX / kTile_px];
    const double farCoc = surfaces.coc_px[surfaces.index(farX, farY)];
    // A pixel may be the near side of several discontinuities: it is one silhouette, of its largest step.
    for (int i : tile)
        if (silhouettes_[size_t(i)].x == nearX && silhouettes_[size_t(i)].y == nearY) {
            Silhouette& known = silhouettes_[size_t(i)];
            if (contrast > known.contrast)
                known.contrast = contrast, known.farCoc_px = farCoc;
            return;
        }
    tile.push_back(int(silhouettes_.size()));
    silhouettes_.push_back({nearX, nearY, surfaces.depth[near], surfaces.coc_px[near], contrast, farCoc});
    reach_px_ = std::max(reach_px_, 0.5 * std::abs(surfaces.coc_px[near]) + 1.0);
}

std::vector<Occluder> OcclusionBuffer::occludersOf(const VisibleSurfaces& surfaces, int x, int y,
                                                   int footprint_px) const
{
    const double depth = surfaces.depth[surfaces.index(x, y)], coc = surfaces.coc_px[surfaces.index(x, y)];
    // Distance from a silhouette to the nearest pixel of the footprint.
    auto distance = [&](const Silhouette& s) {
        return std::hypot(std::max(0, std::abs(s.x - x) - footprint_px), std::max(0, std::abs(s.y - y) - footprint_px));
    };
    std::vector<const Silhouette*> inside;
    const double reach = reach_px_ + footprint_px;
    const int tx0 = std::max(0, int(std::floor((x - reach) / kTile_px)));
    const int tx1 = std::min(tilesX_ - 1, int(std::floor((x + reach) / kTile_px)));
    const int ty0 = std::max(0, int(std::floor((y - reach) / kTile_px)));
    const int ty1 = std::min(tilesY_ - 1, int(std::floor((y + reach) / kTile_px)));
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
            for (int i : tiles_[size_t(ty) * tilesX_ + tx]) {
                const Silhouette& s = silhouettes_[size_t(i)];
                const bool inFront = s.depth <= depth || sameLayer(s.coc_px, coc);
                if (inFront && distance(s) <= 0.5 * std::abs(s.coc_px) + 1.0)
                    inside.push_back(&s);
            }
    std::sort(inside.begin(), inside.end(),
              [](const Silhouette* a, const Silhouette* b) { return a->coc_px < b->coc_px; });
    std::vector<Occluder> occluders;
    for (size_t first = 0; first < inside.size();) {
        size_t last = first;
        double cocSum = 0.0, contrast = 0.0, revealed = inside[first]->farCoc_px;
        for (; last < inside.size() && sameLayer(inside[first]->coc_px, inside[last]->coc_px); ++last) {
            cocSum += inside[last]->coc_px;
            if (inside[last]->contrast > contrast)
                contrast = inside[last]->contrast, revealed = inside[last]->farCoc_px;
        }
        occluders.push_back({cocSum / double(last - first), contrast, revealed});
        first = last;
    }
    return occluders;
}

}  // namespace focus::detail
