// The defocused diffraction pattern of a circular aperture (eqs. 14–19), physically scaled: u = κ·R and
// v = κ·r for a CoC radius R and an image-plane distance r in pixels, κ = lommelVPerPixel (eqs. 17–19). In
// focus it is the lens's real Airy disc; far from focus a disc of radius R with Fresnel rings.
#include <cmath>

#include "detail/psf_kinds.h"
#include "detail/radial_psf.h"
#include "focus/lommel.h"

namespace focus::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// The pattern beyond the geometric edge v = u is kept for this many v: the support then holds all but 2.5 %
/// of the energy 4π at u = 0 (Airy: 1 − J0² − J1² at v = 8π), and less is lost as u grows (1.1 % at u = 500,
/// 0.75 % at u = 2448). PsfBank's normalisation (eq. 24) restores the total.
constexpr double kSkirt_v = 8.0 * kPi;
/// Shell width in v: near the geometric edge the rings are 2π wide in v, so 25 shells (50 samples) per ring;
/// pixel weights then come within 3e-5 of the peak of a 2-D quadrature (psf_test, u = 15).
constexpr double kShellWidth_v = 0.25;

class LommelPsf final : public RadialPsf {
public:
    LommelPsf(double vPerPixel, double aspect) : RadialPsf(aspect), vPerPixel_(vPerPixel) {}

protected:
    double radialIntensity(double r_px, double cocRadius_px) const override
    {
        if (r_px > radialSupport_px(cocRadius_px))
            return 0.0;
        return lommel::intensity(vPerPixel_ * cocRadius_px, vPerPixel_ * r_px);
    }
    double radialSupport_px(double cocRadius_px) const override { return cocRadius_px + kSkirt_v / vPerPixel_; }
    RadialProfile profile(double cocRadius_px) const override
    {
        const double u = vPerPixel_ * cocRadius_px;
        return sampleRadialProfile([&](double r) { return lommel::intensity(u, vPerPixel_ * r); },
                                   radialSupport_px(cocRadius_px), kShellWidth_v / vPerPixel_);
    }
    /// At R = 0 the pattern is the Airy disc of the lens, not a point.
    bool isPoint(double) const override { return false; }

private:
    double vPerPixel_;
};

}  // namespace

std::unique_ptr<Psf> makeLommelPsf(double vPerPixel, double aspect)
{
    return std::make_unique<LommelPsf>(vPerPixel, aspect);
}

}  // namespace focus::detail
