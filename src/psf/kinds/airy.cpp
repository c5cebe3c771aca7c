// The Airy pattern (eq. 13) as a bokeh shape: stretched so its first dark ring lies on the geometric circle of
// confusion, cut at the third dark ring.
#include <cmath>

#include "psf/kinds/kinds.h"
#include "psf/radial_psf.h"

namespace focus::detail {
namespace {

/// The first and third zeros of J1: the first and third dark rings of the Airy pattern.
constexpr double kFirstDarkRing_v = 3.8317059702075125;
constexpr double kThirdDarkRing_v = 10.173468135062722;
/// Shells inside the first dark ring; the rings beyond it are ~π wide in v, about 0.8 CoC radii.
constexpr double kShellsPerCocRadius = 128.0;

class AiryPsf final : public RadialPsf {
public:
    using RadialPsf::RadialPsf;

protected:
    double radialIntensity(double r_px, double cocRadius_px) const override
    {
        const double v = kFirstDarkRing_v * r_px / cocRadius_px;
        if (v > kThirdDarkRing_v)
            return 0.0;
        return v == 0.0 ? 1.0 : std::pow(2.0 * std::cyl_bessel_j(1.0, v) / v, 2);  // eq. 13
    }
    double radialSupport_px(double cocRadius_px) const override
    {
        return cocRadius_px * kThirdDarkRing_v / kFirstDarkRing_v;
    }
    RadialProfile profile(double cocRadius_px) const override
    {
        static const GaussLegendre rule(2);  // Simpson's order, at two evaluations per shell
        const double shell_px = cocRadius_px / kShellsPerCocRadius;
        return profileFromPoints([&](double r) { return radialIntensity(r, cocRadius_px); }, rule,
                                 {radialSupport_px(cocRadius_px), shell_px, shell_px});
    }
};

std::unique_ptr<Psf> make(const PsfParams& params, const Lens&, int, std::string*)
{
    return std::make_unique<AiryPsf>(params.aspect);
}

}  // namespace

const PsfKindEntry kAiryPsfKind{PsfKind::Airy, "airy", nothingToCheck, make};

}  // namespace focus::detail
