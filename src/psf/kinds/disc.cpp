// Geometric optics: the circle of confusion as a uniformly lit disc.
#include "psf/kinds/kinds.h"
#include "psf/radial_psf.h"

namespace focus::detail {
namespace {

class DiscPsf final : public RadialPsf {
public:
    using RadialPsf::RadialPsf;

protected:
    double radialIntensity(double r_px, double cocRadius_px) const override { return r_px <= cocRadius_px ? 1.0 : 0.0; }
    double radialSupport_px(double cocRadius_px) const override { return cocRadius_px; }
    /// One shell of intensity 1: eq. 23 becomes the exact area of the circle inside each pixel.
    RadialProfile profile(double cocRadius_px) const override { return {cocRadius_px, {1.0}, {0.0}}; }
};

std::unique_ptr<Psf> make(const PsfParams& params, const Lens&, int, std::string*)
{
    return std::make_unique<DiscPsf>(params.aspect);
}

}  // namespace

const PsfKindEntry kDiscPsfKind{PsfKind::Disc, "disc", nothingToCheck, make};

}  // namespace focus::detail
