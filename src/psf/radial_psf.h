// The common frame of the radially symmetric PSF kinds (lommel, airy, disc, gaussian): an x-stretch for
// anamorphic bokeh and the shell-by-shell pixel integration of eq. 23.
#pragma once
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include "psf/pixel_integration.h"
#include "focus/psf.h"

namespace focus::detail {

class RadialPsf : public Psf {
public:
    explicit RadialPsf(double aspect) : aspect_(aspect) {}

    double intensity(double x_px, double y_px, double cocRadius_px) const final;
    double supportRadius_px(double cocRadius_px) const final;
    bool hasQuadrantSymmetry() const final { return true; }   // the x-stretch keeps both mirror axes
    bool hasPointSymmetry() const final { return true; }
    void integrateOverPixels(double cocRadius_px, double offsetX_px, double offsetY_px,
                             PsfTable& table) const final;

protected:
    /// Intensity at distance r_px from the image point, before the x-stretch.
    virtual double radialIntensity(double r_px, double cocRadius_px) const = 0;
    /// Radius beyond which radialIntensity is zero, before the x-stretch.
    virtual double radialSupport_px(double cocRadius_px) const = 0;
    /// The profile integrated over pixels: shells fine enough to resolve the finest ring.
    virtual RadialProfile profile(double cocRadius_px) const = 0;
    /// Geometric kinds collapse to a single pixel below kPointCocRadius_px; diffraction does not.
    virtual bool isPoint(double cocRadius_px) const { return cocRadius_px < kPointCocRadius_px; }

private:
    /// profile(cocRadius_px), kept for the last kCachedProfiles radii: the bank integrates the sub-pixel phases
    /// of one radius one after another, and the profile does not depend on the phase.
    std::shared_ptr<const RadialProfile> cachedProfile(double cocRadius_px) const;

    static constexpr size_t kCachedProfiles = 32;

    double aspect_;
    mutable std::mutex cacheMutex_;
    mutable std::vector<std::pair<double, std::shared_ptr<const RadialProfile>>> cache_;  ///< oldest first
};

}  // namespace focus::detail
