// The occlusion buffer of §3.3.2: the silhouettes of the depth map's discontinuities, and for a primary ray the
// occluders among them that its double cone of lens rays meets (Fig. 5).
#pragma once
#include <vector>

#include "frequency/input.h"

namespace focus::detail {

/// An occluder of one primary ray: one layer of silhouettes.
struct Occluder {
    double coc_px;    ///< signed CoC diameter at its depth
    double contrast;  ///< Δ², the square of the radiance step across its silhouette (mean over channels)
    double revealed_coc_px;  ///< signed CoC of what lies beside it and farther: the far side of its largest step
};

/// The pixels of one occluder's layer around a grid pixel, counted row by row, for the share of a nearby pixel's
/// cone of lens rays it covers: the cone at the occluder's depth is the disc of diameter |CoC| (plus half a
/// pixel) around the pixel.
class ConeCoverage {
public:
    /// Counts the pixels of the layer of CoC `coc_px` within reach of the cones of the pixels up to
    /// `footprint_px` from (x, y) along each axis, with their discs grown by up to √2·footprint_px.
    ConeCoverage(const VisibleSurfaces& s, int x, int y, double coc_px, int footprint_px);

    /// The most variance a step of Δ² = 1 gives over the lens of pixel (px, py) (§3.3.2's occluder energy): f(1 −
    /// f) at its largest for a fraction f of the cone covered between the layer's pixels in the disc shrunk and
    /// in the disc grown by `reach_px` (the extent of the pixels it speaks for; at a single pixel, the silhouette's
    /// place within its pixels).
    double stepVariance(int px, int py, double reach_px) const;

private:
    int x0_ = 0, y0_ = 0, width_ = 0, height_ = 0;  ///< the region counted, clipped to the image
    double radius_ = 0.0;                            ///< the cone's radius at the occluder, pixels
    std::vector<int> prefix_;  ///< per row of the region, the layer's pixels left of each column (width_ + 1)

    /// The layer's pixels (qx, qy) with (qx − px)² + (qy − py)² ≤ r².
    long long within(int px, int py, double r) const;
};

class OcclusionBuffer {
public:
    /// Finds every pixel on the near side of a discontinuity: a 4-neighbour not in its layer (sameLayer) and
    /// farther away. Its contrast is the step between the two sides one pixel beyond the (anti-aliased) edge.
    explicit OcclusionBuffer(const VisibleSurfaces& surfaces);

    /// The occluders of the primary ray through pixel (x, y), speaking for the pixels up to `footprint_px` away
    /// along each axis (those a grid pixel is splatted over): silhouettes in front of its visible surface, or on
    /// it, inside the double cone of lens rays of one of those pixels — the disc of diameter |CoC| at the
    /// silhouette's depth around it, plus a pixel for the pixels' own extent. Silhouettes of one layer form one
    /// occluder of their mean CoC and largest contrast (a Dirac in angle per depth, not per pixel of the edge),
    /// revealing the far side of that largest step.
    std::vector<Occluder> occludersOf(const VisibleSurfaces& surfaces, int x, int y, int footprint_px) const;

    size_t silhouettes() const { return silhouettes_.size(); }

private:
    struct Silhouette {
        int x, y;
        double depth, coc_px, contrast;  ///< contrast: mean over channels of Δ²
        double farCoc_px;                ///< the far side's CoC, of the largest step
    };
    static constexpr int kTile_px = 16;
    std::vector<Silhouette> silhouettes_;
    std::vector<std::vector<int>> tiles_;  ///< indices into silhouettes_, per kTile_px square
    int tilesX_ = 0, tilesY_ = 0;
    double reach_px_ = 0.0;  ///< the widest double cone any silhouette can be inside of

    void add(const VisibleSurfaces& surfaces, int nearX, int nearY, int farX, int farY);
};

}  // namespace focus::detail
