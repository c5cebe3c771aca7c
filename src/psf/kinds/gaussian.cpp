// A Gaussian circle of confusion: sigma = CoC radius / 2, cut at 3 sigma.
#include <cmath>

#include "psf/kinds/kinds.h"
#include "psf/radial_psf.h"

namespace focus::detail {
namespace {

constexpr double kSigmaPerCocRadius = 0.5;
constexpr double kSupportSigmas = 3.0;
/// Shells per sigma: the profile's curvature is resolved to ~1e-5 of its peak.
constexpr double kShellsPerSigma = 64.0;

class GaussianPsf final : public RadialPsf {
public:
    using RadialPsf::RadialPsf;

protected:
    double radialIntensity(double r_px, double cocRadius_px) const override
    {
        const double sigma = kSigmaPerCocRadius * cocRadius_px;
        return r_px <= kSupportSigmas * sigma ? std::exp(-0.5 * (r_px * r_px) / (sigma * sigma)) : 0.0;
    }
    double radialSupport_px(double cocRadius_px) const override
    {
        return kSupportSigmas * kSigmaPerCocRadius * cocRadius_px;
    }
    RadialProfile profile(double cocRadius_px) const override
    {
        static const GaussLegendre rule(2);  // Simpson's order, at two evaluations per shell
        const double shell_px = kSigmaPerCocRadius * cocRadius_px / kShellsPerSigma;
        return profileFromPoints([&](double r) { return radialIntensity(r, cocRadius_px); }, rule,
                                 {radialSupport_px(cocRadius_px), shell_px, shell_px});
    }
};

std::unique_ptr<Psf> make(const PsfParams& params, const Lens&, int, std::string*)
{
    return std::make_unique<GaussianPsf>(params.aspect);
}

}  // namespace

const PsfKindEntry kGaussianPsfKind{PsfKind::Gaussian, "gaussian", nothingToCheck, make};

}  // namespace focus::detail
