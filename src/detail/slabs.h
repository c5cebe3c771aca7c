// The depth slabs of the layered defocus. Samples of one slab spread and add without occluding one another;
// slabs composite front to back with `over`, which is where occlusion enters. Slabs are intervals of the signed
// circle-of-confusion radius, so that within one every sample blurs alike: the error of adding instead of
// occluding is bounded by the slab's spread of radii.
#pragma once
#include "focus/lens.h"

namespace focus::detail {

/// Slab k holds the signed CoC radii r whose position u(r) rounds to k: u = r / w while |r| ≤ w/κ, and grows
/// logarithmically beyond (u = ±(1/κ)(1 + ln(κ|r|/w))), so a slab is w px wide near focus and κ·|r| far from it.
class SlabScale {
public:
    SlabScale(double width_px, double relativeWidth);

    int slab(double radius_px) const;
    /// The radii slab k spans: [lowerRadius_px(k), upperRadius_px(k)).
    double lowerRadius_px(int k) const { return radiusAt(k - 0.5); }
    double upperRadius_px(int k) const { return radiusAt(k + 0.5); }

private:
    double position(double radius_px) const;
    double radiusAt(double position) const;

    double width_px_, relativeWidth_, knee_px_;
};

/// The signed CoC radius of a depth and back: r(z) = r∞ · (1 − z_f / z) for both CoC models (each is
/// aperture · film distance · (1/z_f − 1/z), eq. 9), with r∞ the radius of a point at infinity.
class DepthCoc {
public:
    /// Radii in output pixels of an input `inputWidth_px` wide holding `supersample` samples per output pixel.
    DepthCoc(const Lens& lens, int inputWidth_px, int supersample);

    /// Signed radius of planar depth `depth` (scene units); r∞ for +inf, NaN for depths that are not positive.
    double radius_px(double depth) const;
    /// The depth of signed radius r; +inf at and beyond r∞.
    double depth(double radius_px) const;

private:
    const Lens* lens_;
    int inputWidth_px_, supersample_;
    double infinityRadius_px_, focusDepth_;
};

}  // namespace focus::detail
