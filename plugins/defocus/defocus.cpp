// --defocus replaces the top image (flat with depth, or deep) with its refocusing through the session's lens, or
// the lens its header describes (Potmesil & Chakravarty §3.2): every sample spread with the PSF of its circle
// of confusion, then the depth slabs composited with `over` (method=fft, the default, convolves each slab in
// the frequency domain, §5; method=layered scatters every sample) or normalised per pixel (eq. 22,
// method=potmesil).
#include "focus/camera.h"
#include "focus/cli/command.h"
#include "focus/defocus.h"
#include "focus/non_finite.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

namespace {

const std::vector<std::pair<std::string, std::string>> kDefocusModifiers = {
    {"method", "fft (default: depth slabs composited with over, each convolved in the frequency domain, so the "
               "cost barely grows with the blur; flat or deep input), layered (the same, every sample scattered: "
               "the reference) or potmesil (eq. 22, flat)"},
    {"psf", "point-spread function: lommel, airy, disc (default), gaussian, blades or image"},
    {"wavelength", "lommel: wavelength, nm (default 550)"},
    {"wavelengths", "lommel: R,G,B wavelengths, nm (e.g. 610,550,465): a bank and a normalisation per colour"},
    {"blades", "blades: number of iris blades, at least 3 (default 6)"},
    {"rotation", "blades, image: rotation of the iris, degrees"},
    {"roundness", "blades: 0 = straight-edged polygon (default), 1 = circle"},
    {"aspect", "kernel width / height (anamorphic bokeh; default 1)"},
    {"kernel", "image: the bokeh kernel image file (implies psf=image)"},
    {"supersample", "input samples per output pixel along each axis (default 1); the output is that much smaller"},
    {"z", "depth channel of a flat image (default Z, else depth.Z, else the first *.Z; in a multi-layer image "
          "each layer's own)"},
    {"layer", "multi-layer image: refocus this layer alone (its Depth.Z or Z); default every layer by its own depth"},
    {"data", "channels carried through unblurred, from the nearest sample: a comma-separated list, or none (only "
             "depth); default: ids, normals, positions, motion and other passes by name (docs/commands.md)"},
    {"depthmode", "how depth is stored: z (planar, default), radial (from the eye), inverse (1/z), normalized"},
    {"near", "depthmode=normalized: the depth of 0"},
    {"far", "depthmode=normalized: the depth of 1"},
    {"units", "unit of the stored depth: mm, cm, m, in, ft (default: the lens's units)"},
    {"zpremult", "1 = the flat depth channel is premultiplied by alpha (divided by A before use)"},
    {"coc", "layered, fft: 1 = add a channel coc, the signed CoC diameter (px) of what each pixel shows"},
    {"matte", "layered, fft: 1 = add a channel focus, the pixel's coverage by surfaces within the depth of field"},
    {"slab", "layered, fft: slab width in CoC radius near focus, px (default 1; far from it 1/8 of the radius)"},
    {"fftmerge", "fft: tables at most this many ladder steps apart share one within a slab (default 0: exact)"},
    {"cell", "layered, fft: widest cell of the coarse grids wide blurs merge their in-fill on (and with fft "
             "convolve on), px: 1, 2, 4, 8 or 16 (default 16; 1 = the output's own pixels)"},
    {"infill", "layered, fft: 1 = estimate hidden surfaces from neighbouring pixels (default), 0 = leave them empty"},
    {"interp", "between PSF tables: nearest (default, as the paper) or linear"},
    {"tolerance", "largest L1 difference between neighbouring PSF tables, in (0, 2] (default 0.02)"},
    {"normalize", "potmesil: 1 = divide by the summed weights (eq. 22, default); 0 = keep the flux"},
    {"nonfinite", "samples with NaN/Inf colour: drop (default; they spread nothing) or clamp (NaN -> 0, Inf -> the "
                  "channel's largest finite value)"},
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

constexpr int kMostInt = std::numeric_limits<int>::max();

bool positive(double x) { return x > 0.0; }
bool unitInterval(double x) { return x >= 0.0 && x <= 1.0; }
bool anyAngle(double) { return true; }
bool l1Distance(double x) { return x > 0.0 && x <= 2.0; }

/// key=NAME, one of `names`, into `value` by the library's `parse`.
template <class T, class Parse>
bool readChoice(const focus::Modifiers& m, const char* key, Parse parse, const std::vector<std::string>& names,
                T& value, std::string& why)
{
    std::string name;
    if (!m.getChoice(key, names, name, &why))
        return false;
    if (name.empty())
        return true;  // not given
    const std::optional<T> parsed = parse(name);
    if (!parsed) {
        why = std::string(key) + "=" + name + " is not known to the library";
        return false;
    }
    value = *parsed;
    return true;
}

/// psf= and kernel=: kernel= alone selects psf=image, psf=image needs kernel=.
bool readKind(const focus::Modifiers& m, focus::PsfParams& psf, std::string& why)
{
    if (!readChoice(m, "psf", focus::parsePsfKind, {"lommel", "airy", "disc", "gaussian", "blades", "image"},
                    psf.kind, why))
        return false;
    if (!m.has("psf") && m.has("kernel"))
        psf.kind = focus::PsfKind::Image;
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
    std::string interp = "nearest";
    if (!m.getChoice("interp", {"nearest", "linear"}, interp, &why))
        return false;
    options.bank.interpolation =
        interp == "linear" ? focus::TableInterpolation::Linear : focus::TableInterpolation::Nearest;
    return m.getFlag("normalize", options.normalize, &why)
           && readNumber(m, "tolerance", options.bank.maxNeighbourDifference, l1Distance, "lie in (0, 2]", why);
}

/// depthmode=, near=, far=, units=, zpremult=.
bool readDepthInterpretation(const focus::Modifiers& m, focus::DepthInterpretation& depth, std::string& why)
{
    focus::LengthUnit units = focus::LengthUnit::Metre;
    if (!readChoice(m, "depthmode", focus::parseDepthMode, {"z", "radial", "inverse", "normalized"}, depth.mode, why)
        || !readChoice(m, "units", focus::parseLengthUnit, {"mm", "cm", "m", "in", "ft"}, units, why)
        || !m.getNumber("near", depth.near, &why) || !m.getNumber("far", depth.far, &why)
        || !m.getFlag("zpremult", depth.premultiplied, &why))
        return false;
    if (m.has("units"))
        depth.units = units;
    why = focus::validateDepthInterpretation(depth);
    return why.empty();
}

/// cell=: a power of two from 1 to 16 px.
bool readCell(const focus::Modifiers& m, int& cell_px, std::string& why)
{
    if (!m.getInt("cell", cell_px, 1, 16, &why))
        return false;
    if ((cell_px & (cell_px - 1)) == 0)
        return true;
    why = "cell=" + m.get("cell") + " must be 1, 2, 4, 8 or 16 (px)";
    return false;
}

bool readMethodOptions(const focus::Modifiers& m, focus::DefocusOptions& options, std::string& why)
{
    return readChoice(m, "method", focus::parseDefocusMethod, {"fft", "layered", "potmesil"}, options.method, why)
           && m.getInt("fftmerge", options.fftMergedLevels, 0, kMostInt, &why)
           && readCell(m, options.coarsestCell_px, why)
           && m.getFlag("coc", options.cocChannel, &why) && m.getFlag("matte", options.focusMatte, &why)
           && m.getFlag("infill", options.inFill, &why)
           && readNumber(m, "slab", options.slabWidth_px, positive, "be a positive number of px", why);
}

bool readOptions(const focus::Modifiers& m, focus::DefocusOptions& options, std::string& why)
{
    focus::PsfParams& psf = options.psf;
    options.depthChannel = m.get("z");
    options.layer = m.get("layer");
    if (m.has("data")) {
        const std::string list = m.get("data");
        options.data.listed = list == "none" ? std::vector<std::string>{} : OIIO::Strutil::splits(list, ",");
    }
    return readChoice(m, "nonfinite", focus::parseNonFinitePolicy, {"drop", "clamp"}, options.nonFinite, why)
           && readKind(m, psf, why)
           && readNumber(m, "wavelength", psf.wavelength_nm, positive, "be a positive number of nm", why)
           && readWavelengths(m, options, why) && m.getInt("blades", psf.blades, 3, kMostInt, &why)
           && readNumber(m, "rotation", psf.rotation_deg, anyAngle, "be an angle in degrees", why)
           && readNumber(m, "roundness", psf.roundness, unitInterval, "lie in [0, 1]", why)
           && readNumber(m, "aspect", psf.aspect, positive, "be a positive width/height ratio", why)
           && m.getInt("supersample", options.supersample, 1, kMostInt, &why) && readTableOptions(m, options, why)
           && readDepthInterpretation(m, options.depth, why) && readMethodOptions(m, options, why);
}

std::string describe(const focus::DefocusOptions& options, const focus::DefocusStats& stats)
{
    std::string line = OIIO::Strutil::fmt::format(
        "defocus: {} samples ({} skipped), max CoC {:.2f} px, {} table levels (max neighbour L1 {:.4f}, {:.1f} KiB), "
        "bank {:.1f} ms, scatter {:.1f} ms",
        stats.samples, stats.skippedSamples, stats.maxCocDiameter_px, stats.bankLevels, stats.maxNeighbourDifference,
        stats.bankBytes / 1024.0, stats.bankSeconds * 1e3, stats.scatterSeconds * 1e3);
    if (options.method != focus::DefocusMethod::Potmesil)
        line += OIIO::Strutil::fmt::format(
            "; layered: {} slabs, {} fragments + {} in-filled; samples {:.1f} ms, slabs {:.1f} ms, in-fill {:.1f} ms",
            stats.slabs, stats.fragments, stats.filledFragments, stats.sampleSeconds * 1e3,
            stats.fragmentSeconds * 1e3, stats.inFillSeconds * 1e3);
    if (options.method == focus::DefocusMethod::Fft)
        line += OIIO::Strutil::fmt::format("; fft: {} slab tables convolved", stats.fftKernels);
    return line;
}

/// One line for the samples that could not be spread as they were; empty when every one could. Dropped
/// samples had their depth made NaN, so defocus() counted them among the skipped too.
std::string unusableSamples(const focus::DefocusOptions& options, long long nonFinite, long long skipped)
{
    const bool dropped = options.nonFinite == focus::NonFinitePolicy::Drop;
    const long long badDepth = std::max(0LL, skipped - (dropped ? nonFinite : 0));
    std::vector<std::string> parts;
    if (nonFinite > 0)
        parts.push_back(std::string(dropped ? "dropped " : "clamped ") + std::to_string(nonFinite)
                        + " samples with NaN or infinite colour");
    if (badDepth > 0)
        parts.push_back("skipped " + std::to_string(badDepth) + " samples whose depth is not a positive number");
    return parts.empty() ? std::string() : "--defocus: " + OIIO::Strutil::join(parts, "; ");
}

/// The session's lens, or without --lens the one the image's header describes (--camera's rule).
bool runDefocus(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&)
{
    focus::StackImage* top = s.top("--defocus");
    focus::Lens lens;
    if (!top || !s.lensFor("--defocus", *top, lens))
        return false;
    focus::DefocusOptions options;
    std::string why;
    if (!readOptions(m, options, why))
        return s.fail("--defocus: " + why);
    options.releaseFreedMemory = true;  // focustool owns its process
    focus::DefocusStats stats;
    options.stats = &stats;
    options.progress = s.progress("defocus");
    auto result = std::make_shared<OIIO::ImageBuf>();
    if (!focus::defocus(*result, *top->buf, lens, options, {}, s.nthreads))
        return s.fail("--defocus " + top->name + ": " + result->geterror());
    s.info(describe(options, stats));
    for (const focus::DefocusStats::Layer& layer : stats.layers)
        s.info("defocus: layer " + (layer.name.empty() ? std::string("(unprefixed)") : layer.name) + ": depth "
               + layer.depthChannel + ", spread " + OIIO::Strutil::join(layer.spread, ","));
    if (const std::string warning = unusableSamples(options, stats.nonFiniteSamples, stats.skippedSamples);
        !warning.empty())
        s.warn(warning);
    top->buf = std::move(result);
    top->name = "defocus(" + top->name + ")";
    return true;
}

focus::CommandRegistrar defocusCommand{focus::Command{
    "--defocus", "", 0, "Refocus the top image (RGBA + depth, or deep) through --lens, or the lens in its header",
    kDefocusModifiers,
    runDefocus, /*wholeFrame=*/true}};

}  // namespace
