// --defocus replaces the top image with its refocusing through the session's lens (Potmesil & Chakravarty
// §3.2): every sample spread with the PSF of its circle of confusion, normalised per pixel (eq. 22).
#include "focus/command.h"
#include "focus/defocus.h"

#include <OpenImageIO/strutil.h>

#include <cmath>
#include <cstdlib>

namespace {

const std::vector<std::pair<std::string, std::string>> kDefocusModifiers = {
    {"psf", "point-spread function: lommel, airy, disc (default), gaussian, blades or image"},
    {"wavelength", "lommel: wavelength, nm (default 550)"},
    {"wavelengths", "lommel: R,G,B wavelengths, nm (e.g. 610,550,465): a bank and a normalisation per colour"},
    {"blades", "blades: number of iris blades, at least 3 (default 6)"},
    {"rotation", "blades, image: rotation of the iris, degrees"},
    {"roundness", "blades: 0 = straight-edged polygon (default), 1 = circle"},
    {"aspect", "kernel width / height (anamorphic bokeh; default 1)"},
    {"kernel", "image: the bokeh kernel image file (implies psf=image)"},
    {"supersample", "input samples per output pixel along each axis (default 1); the output is that much smaller"},
    {"z", "depth channel (default Z, else depth.Z)"},
    {"interp", "between PSF tables: nearest (default, as the paper) or linear"},
    {"tolerance", "largest L1 difference between neighbouring PSF tables, in (0, 2] (default 0.02)"},
    {"normalize", "1 = divide by the summed weights (eq. 22, default); 0 = keep the flux"},
};

/// A number modifier that must satisfy `ok`; `rule` completes "key=value must …" when it does not.
bool readNumber(const focus::Modifiers& m, const char* key, double& value, bool (*ok)(double), const char* rule,
                std::string& why)
{
    if (!m.has(key))
        return true;
    if (!m.getNumber(key, value, &why))
        return false;
    if (ok(value))
        return true;
    why = std::string(key) + "=" + m.get(key) + " must " + rule;
    return false;
}

bool readInt(const focus::Modifiers& m, const char* key, int& value, int least, std::string& why)
{
    if (!m.has(key))
        return true;
    if (!m.getInt(key, value, &why))
        return false;
    if (value >= least)
        return true;
    why = std::string(key) + "=" + m.get(key) + " must be at least " + std::to_string(least);
    return false;
}

bool positive(double x) { return x > 0.0; }
bool unitInterval(double x) { return x >= 0.0 && x <= 1.0; }
bool anyAngle(double) { return true; }
bool l1Distance(double x) { return x > 0.0 && x <= 2.0; }

/// psf= and kernel=: kernel= alone selects psf=image, psf=image needs kernel=.
bool readKind(const focus::Modifiers& m, focus::PsfParams& psf, std::string& why)
{
    if (m.has("psf")) {
        const auto kind = focus::parsePsfKind(m.get("psf"));
        if (!kind) {
            why = "psf=" + m.get("psf") + " is not one of lommel, airy, disc, gaussian, blades, image";
            return false;
        }
        psf.kind = *kind;
    } else if (m.has("kernel")) {
        psf.kind = focus::PsfKind::Image;
    }
    psf.imagePath = m.get("kernel");
    if (psf.kind == focus::PsfKind::Image && psf.imagePath.empty()) {
        why = "psf=image needs kernel=FILE";
        return false;
    }
    return true;
}

/// wavelengths=R,G,B (lommel only).
bool readWavelengths(const focus::Modifiers& m, focus::DefocusOptions& options, std::string& why)
{
    if (!m.has("wavelengths"))
        return true;
    if (options.psf.kind != focus::PsfKind::Lommel) {
        why = "wavelengths= applies to psf=lommel only";
        return false;
    }
    const std::vector<std::string> parts = OIIO::Strutil::splits(m.get("wavelengths"), ",");
    for (const std::string& part : parts) {
        char* end = nullptr;
        const double nm = std::strtod(part.c_str(), &end);
        if (part.empty() || *end != '\0' || !std::isfinite(nm) || nm <= 0.0) {
            why = "wavelengths=" + m.get("wavelengths") + ": \"" + part + "\" is not a positive number of nm";
            return false;
        }
        options.channelWavelengths_nm.push_back(nm);
    }
    if (options.channelWavelengths_nm.size() != 3) {
        why = "wavelengths=" + m.get("wavelengths") + " needs three values, R,G,B";
        return false;
    }
    return true;
}

bool readTableOptions(const focus::Modifiers& m, focus::DefocusOptions& options, std::string& why)
{
    const std::string interp = m.get("interp", "nearest");
    if (interp != "nearest" && interp != "linear") {
        why = "interp=" + interp + " is not nearest or linear";
        return false;
    }
    options.bank.interpolation =
        interp == "linear" ? focus::TableInterpolation::Linear : focus::TableInterpolation::Nearest;
    const std::string normalize = m.get("normalize", "1");
    if (normalize != "0" && normalize != "1") {
        why = "normalize=" + normalize + " is not 0 or 1";
        return false;
    }
    options.normalize = normalize == "1";
    return readNumber(m, "tolerance", options.bank.maxNeighbourDifference, l1Distance, "lie in (0, 2]", why);
}

bool readOptions(const focus::Modifiers& m, focus::DefocusOptions& options, std::string& why)
{
    focus::PsfParams& psf = options.psf;
    options.depthChannel = m.get("z");
    return readKind(m, psf, why)
           && readNumber(m, "wavelength", psf.wavelength_nm, positive, "be a positive number of nm", why)
           && readWavelengths(m, options, why) && readInt(m, "blades", psf.blades, 3, why)
           && readNumber(m, "rotation", psf.rotation_deg, anyAngle, "be an angle in degrees", why)
           && readNumber(m, "roundness", psf.roundness, unitInterval, "lie in [0, 1]", why)
           && readNumber(m, "aspect", psf.aspect, positive, "be a positive width/height ratio", why)
           && readInt(m, "supersample", options.supersample, 1, why) && readTableOptions(m, options, why);
}

std::string describe(const focus::DefocusStats& stats)
{
    return OIIO::Strutil::fmt::format(
        "defocus: {} samples ({} skipped), max CoC {:.2f} px, {} table levels (max neighbour L1 {:.4f}, {:.1f} KiB), "
        "bank {:.1f} ms, scatter {:.1f} ms",
        stats.samples, stats.skippedSamples, stats.maxCocDiameter_px, stats.bankLevels, stats.maxNeighbourDifference,
        stats.bankBytes / 1024.0, stats.bankSeconds * 1e3, stats.scatterSeconds * 1e3);
}

bool runDefocus(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&)
{
    if (!s.lensGiven)
        return s.fail("--defocus needs --lens:focal=…:fstop=…:focus=… first");
    focus::StackImage* top = s.top("--defocus");
    if (!top)
        return false;
    focus::DefocusOptions options;
    std::string why;
    if (!readOptions(m, options, why))
        return s.fail("--defocus: " + why);
    focus::DefocusStats stats;
    options.stats = &stats;
    options.progress = s.progress("defocus");
    auto result = std::make_shared<OIIO::ImageBuf>();
    if (!focus::defocus(*result, *top->buf, s.lens, options, {}, s.nthreads))
        return s.fail("--defocus: " + result->geterror());
    s.info(describe(stats));
    top->buf = std::move(result);
    top->name = "defocus(" + top->name + ")";
    return true;
}

focus::CommandRegistrar defocusCommand{focus::Command{
    "--defocus", "", 0, "Refocus the top image (RGBA + depth) through the lens set by --lens", kDefocusModifiers,
    runDefocus}};

}  // namespace
