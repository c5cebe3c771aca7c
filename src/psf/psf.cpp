#include "focus/psf.h"

#include <cmath>

#include <OpenImageIO/strutil.h>

#include "psf/kinds/kinds.h"

namespace focus {

namespace detail {

std::string psfParamProblem(const char* name, double value, const char* why)
{
    return OIIO::Strutil::sprintf("psf %s=%g ", name, value) + why;
}

}  // namespace detail

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Every kind, in any order: the registration of psf/kinds/.
constexpr const detail::PsfKindEntry* kKinds[] = {
    &detail::kLommelPsfKind,   &detail::kAiryPsfKind,   &detail::kDiscPsfKind,
    &detail::kGaussianPsfKind, &detail::kBladesPsfKind, &detail::kImagePsfKind,
};

const detail::PsfKindEntry* entryOf(PsfKind kind)
{
    for (const detail::PsfKindEntry* entry : kKinds)
        if (entry->kind == kind)
            return entry;
    return nullptr;
}

}  // namespace

std::optional<PsfKind> parsePsfKind(const std::string& name)
{
    for (const detail::PsfKindEntry* entry : kKinds)
        if (name == entry->name)
            return entry->kind;
    return std::nullopt;
}

const char* psfKindName(PsfKind kind)
{
    const detail::PsfKindEntry* entry = entryOf(kind);
    return entry ? entry->name : "unknown";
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
    const detail::PsfKindEntry* entry = entryOf(params.kind);
    std::string why = !entry ? "unknown psf kind"
                      : !(std::isfinite(params.aspect) && params.aspect > 0.0)
                          ? detail::psfParamProblem("aspect", params.aspect, "must be a positive width/height ratio")
                          : entry->whyUnusable(params, lens, imageWidth_px);
    if (!why.empty()) {
        if (error)
            *error = why;
        return nullptr;
    }
    return entry->make(params, lens, imageWidth_px, error);
}

}  // namespace focus
