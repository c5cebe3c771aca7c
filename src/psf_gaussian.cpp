// A Gaussian circle of confusion: sigma = CoC radius / 2, cut at 3 sigma.
#include <cmath>

#include "detail/psf_kinds.h"
#include "detail/radial_psf.h"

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

}  // namespace

std::unique_ptr<Psf> makeGaussianPsf(double aspect) { return std::make_unique<GaussianPsf>(aspect); }

}  // namespace focus::detail
