#include "focus/psf.h"

#include <cmath>

#include <OpenImageIO/strutil.h>

#include "detail/psf_kinds.h"

namespace focus {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct KindName {
    PsfKind kind;
    const char* name;
};

constexpr KindName kKindNames[] = {
    {PsfKind::Lommel, "lommel"}, {PsfKind::Airy, "airy"},     {PsfKind::Disc, "disc"},
    {PsfKind::Gaussian, "gaussian"}, {PsfKind::Blades, "blades"}, {PsfKind::Image, "image"},
};

bool isPositive(double x) { return std::isfinite(x) && x > 0.0; }

/// Empty when `params` and the lens suit params.kind; otherwise one line saying which value is wrong.
std::string whyUnusable(const PsfParams& params, const Lens& lens, int imageWidth_px)
{
    if (!isPositive(params.aspect))
        return OIIO::Strutil::sprintf("psf aspect=%g", params.aspect) + " must be a positive width/height ratio";
    switch (params.kind) {
    case PsfKind::Lommel:
        if (!isPositive(params.wavelength_nm))
            return OIIO::Strutil::sprintf("psf wavelength=%g", params.wavelength_nm) + " nm must be positive";
        if (!isPositive(lens.fNumber) || !isPositive(lens.sensorWidth_mm) || imageWidth_px <= 0)
            return "psf lommel needs a positive f-number, sensor width and image width";
        return "";
    case PsfKind::Blades:
        if (params.blades < 3)
            return "psf blades=" + std::to_string(params.blades) + ": an iris needs at least 3 blades";
        if (!(params.roundness >= 0.0 && params.roundness <= 1.0))
            return OIIO::Strutil::sprintf("psf roundness=%g", params.roundness) + " must lie in [0, 1]";
        if (!std::isfinite(params.rotation_deg))
            return "psf rotation must be a finite angle in degrees";
        return "";
    case PsfKind::Image:
        if (!std::isfinite(params.rotation_deg))
            return "psf rotation must be a finite angle in degrees";
        return params.imagePath.empty() ? "psf image needs a kernel image file" : "";
    default:
        return "";
    }
}

}  // namespace

std::optional<PsfKind> parsePsfKind(const std::string& name)
{
    for (const KindName& entry : kKindNames)
        if (name == entry.name)
            return entry.kind;
    return std::nullopt;
}

const char* psfKindName(PsfKind kind)
{
    for (const KindName& entry : kKindNames)
        if (kind == entry.kind)
            return entry.name;
    return "unknown";
}

double lommelVPerPixel(const Lens& lens, int imageWidth_px, double wavelength_nm)
{
    // v = k (d/2F) r'' (eq. 17) with k = 2π/λ, d/F = 1/n and r'' one pixel pitch.
    const double pitch_mm = lens.sensorWidth_mm / imageWidth_px;
    const double wavelength_mm = wavelength_nm * 1e-6;
    return kPi * pitch_mm / (wavelength_mm * lens.fNumber);
}

std::unique_ptr<Psf> makePsf(const PsfParams& params, const Lens& lens, int imageWidth_px, std::string* error)
{
    const std::string why = whyUnusable(params, lens, imageWidth_px);
    if (!why.empty()) {
        if (error)
            *error = why;
        return nullptr;
    }
    switch (params.kind) {
    case PsfKind::Lommel:
        return detail::makeLommelPsf(lommelVPerPixel(lens, imageWidth_px, params.wavelength_nm), params.aspect);
    case PsfKind::Airy: return detail::makeAiryPsf(params.aspect);
    case PsfKind::Disc: return detail::makeDiscPsf(params.aspect);
    case PsfKind::Gaussian: return detail::makeGaussianPsf(params.aspect);
    case PsfKind::Blades:
        return detail::makeBladesPsf(params.blades, params.rotation_deg, params.roundness, params.aspect);
    case PsfKind::Image: return detail::makeImagePsf(params.imagePath, params.rotation_deg, params.aspect, error);
    }
    if (error)
        *error = "unknown psf kind";
    return nullptr;
}

}  // namespace focus
