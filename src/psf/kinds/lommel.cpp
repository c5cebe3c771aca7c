// The defocused diffraction pattern of a circular aperture (eqs. 14–19), physically scaled: u = κ·R and
// v = κ·r for a CoC radius R and an image-plane distance r in pixels, κ = lommelVPerPixel (eqs. 17–19). In
// focus it is the lens's real Airy disc; far from focus a disc of radius R with Fresnel rings.
#include <algorithm>
#include <cmath>

#include "math/lommel_march.h"
#include "psf/kinds/kinds.h"
#include "psf/radial_psf.h"
#include "focus/lommel.h"

namespace focus::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// The pattern beyond the geometric edge v = u is kept for this many v: the support then holds all but 2.5 %
/// of the energy 4π at u = 0 (Airy: 1 − J0² − J1² at v = 8π), and less is lost as u grows (1.1 % at u = 500,
/// 0.75 % at u = 2448). PsfBank's normalisation (eq. 24) restores the total.
constexpr double kSkirt_v = 8.0 * kPi;
/// Shells are as fine as the pixel integration needs to follow each pixel's share of the circles (eq. 23),
/// whatever the rings inside them, whose moments are integrated exactly (radial_profile.h): 1/32 px, and at least
/// 128 over the support, where the lens's Airy core is a fraction of a pixel and its peak meets a pixel's side.
constexpr double kShellWidth_px = 1.0 / 32.0;
constexpr double kMinShells = 128.0;
/// Near focus, where a march would need panels finer than the chirp, the series (lommel::intensity) serve on
/// panels of one v with 4 Gauss points: the pattern's rings are ≥ π wide in v, so a panel meets them to ~1e-8.
constexpr double kSeriesPanel_v = 1.0;
constexpr int kSeriesPoints = 4;
/// The wavelengths the pattern is computed for. Its scale κ grows as 1/λ and the work of a table with κ·R (u),
/// and its skirt in pixels as λ: far outside light's range, a table would take hours or more memory than the
/// machine has.
constexpr double kShortestWavelength_nm = 100.0;
constexpr double kLongestWavelength_nm = 20000.0;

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
        const double u = vPerPixel_ * cocRadius_px, support_px = radialSupport_px(cocRadius_px);
        const double shell_px = std::min(kShellWidth_px, support_px / kMinShells);
        if (u >= LommelMarch::kMarchFromU)
            return marchedProfile(u, {support_px, shell_px, LommelMarch::kMaxPanel_v / vPerPixel_});
        return seriesProfile(u, {support_px, shell_px, kSeriesPanel_v / vPerPixel_});
    }
    /// At R = 0 the pattern is the Airy disc of the lens, not a point.
    bool isPoint(double) const override { return false; }

private:
    /// O(1) per node: eq. 14 integrated along v (lommel_march.h).
    RadialProfile marchedProfile(double u, const ShellLayout& layout) const
    {
        LommelMarch march(u, vPerPixel_ * panelWidth_px(layout));
        return profileFromPanels([&](double, double, double* intensity) { march.nextPanel(intensity); },
                                 LommelMarch::rule(), layout);
    }

    /// O(v) per node, but near focus v stays below u + 8π < 16π.
    RadialProfile seriesProfile(double u, const ShellLayout& layout) const
    {
        static const GaussLegendre rule(kSeriesPoints);
        return profileFromPoints([&](double r) { return lommel::intensity(u, vPerPixel_ * r); }, rule, layout);
    }

    double vPerPixel_;
};

std::string whyUnusable(const PsfParams& params, const Lens& lens, int imageWidth_px)
{
    if (!(params.wavelength_nm >= kShortestWavelength_nm && params.wavelength_nm <= kLongestWavelength_nm))
        return psfParamProblem("wavelength", params.wavelength_nm,
                               "nm lies outside 100–20000 nm (ultraviolet to thermal infrared)");
    if (!(lens.fNumber > 0.0 && std::isfinite(lens.fNumber)) || !(lens.sensorWidth_mm > 0.0)
        || !std::isfinite(lens.sensorWidth_mm) || imageWidth_px <= 0)
        return "psf lommel needs a positive f-number, sensor width and image width";
    return "";
}

std::unique_ptr<Psf> make(const PsfParams& params, const Lens& lens, int imageWidth_px, std::string*)
{
    return std::make_unique<LommelPsf>(lommelVPerPixel(lens, imageWidth_px, params.wavelength_nm), params.aspect);
}

}  // namespace

const PsfKindEntry kLommelPsfKind{PsfKind::Lommel, "lommel", whyUnusable, make};

}  // namespace focus::detail
