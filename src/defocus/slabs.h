// The depth slabs of the layered defocus. Samples of one slab spread and add without occluding one another;
// slabs composite front to back with `over`, which is where occlusion enters. Slabs are intervals of the signed
// circle-of-confusion radius, so that within one every sample blurs alike: the error of adding instead of
// occluding is bounded by the slab's spread of radii.
#pragma once
#include <cmath>
#include <limits>
#include <vector>

#include "focus/lens.h"

namespace focus::detail {

/// Slab k holds the signed CoC radii r whose position u(r) rounds to k: u = r / w while |r| ≤ w/κ, and grows
/// logarithmically beyond (u = ±(1/κ)(1 + ln(κ|r|/w))), so a slab is w px wide near focus and κ·|r| far from it.
class SlabScale {
public:
    SlabScale(double width_px, double relativeWidth);

    /// round(u(r)), half away from zero: the slab of every sample, several times over, so beyond the knee it is
    /// found among the slabs' edges instead of by a logarithm (which decides only within 10⁻⁹ of an edge).
    int slab(double radius_px) const;
    /// The radii slab k spans: [lowerRadius_px(k), upperRadius_px(k)).
    double lowerRadius_px(int k) const { return radiusAt(k - 0.5); }
    double upperRadius_px(int k) const { return radiusAt(k + 0.5); }

private:
    double position(double radius_px) const;
    double radiusAt(double position) const;
    /// slab() of |r| > w/κ.
    int farSlab(double absRadius_px) const;

    double width_px_, relativeWidth_, knee_px_;
    int farFirst_;                 ///< the slab just beyond the knee
    std::vector<double> farEdges_;  ///< where slabs farFirst_ + 1, + 2, … begin
};

/// The signed CoC radius of a depth and back: r(z) = r∞ · (1 − z_f / z) for both CoC models (each is
/// aperture · film distance · (1/z_f − 1/z), eq. 9), with r∞ the radius of a point at infinity.
class DepthCoc {
public:
    /// Radii in output pixels of an input `inputWidth_px` wide holding `supersample` samples per output pixel.
    DepthCoc(const Lens& lens, int inputWidth_px, int supersample);

    /// Signed radius of planar depth `depth` (scene units); r∞ for +inf, NaN for depths that are not positive.
    /// sampleCocRadius_px's arithmetic, operation for operation (the same doubles), with the lens's factors taken
    /// once: the layered defocus asks it of every sample several times.
    double radius_px(double depth) const
    {
        if (std::isinf(depth) && depth > 0.0)
            return infinityRadius_px_;
        if (!std::isfinite(depth) || !(depth > 0.0))
            return std::numeric_limits<double>::quiet_NaN();
        const double diameter_px = apertureFilm_mm2_ * (inverseFocus_per_mm_ - 1.0 / (depth * unit_mm_)) * pixels_per_mm_;
        return std::isfinite(diameter_px) ? 0.5 * diameter_px / supersample_ : std::numeric_limits<double>::quiet_NaN();
    }
    /// The depth of signed radius r; +inf at and beyond r∞.
    double depth(double radius_px) const;

private:
    int supersample_;
    double unit_mm_, inverseFocus_per_mm_, apertureFilm_mm2_, pixels_per_mm_;  ///< as signedCircleOfConfusion_px
    double infinityRadius_px_, focusDepth_;
};

}  // namespace focus::detail
