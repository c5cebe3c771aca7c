// --freqmap replaces the top image (RGBA + depth, flat or deep) with the frequency maps of Soler et al. 2009
// through the session's lens: bandwidth, density, lensvariance, lenssamples; png=1 also writes previews.
#include "focus/cli/command.h"
#include "focus/frequency.h"
#include "focus/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <cmath>

namespace {

const std::vector<std::pair<std::string, std::string>> kFreqmapModifiers = {
    {"grid", "spacing of the analysed pixels (default 4: 1/16 of them; the paper's 1/10–1/100 is 3–10)"},
    {"window", "side of the local spectrum's window, a power of two in 8–64 (default 16)"},
    {"k", "quality k of eq. 6, n = k·(σ²)^(1/1.5); a target RMS error ε gives k = ε^(−4/3) (default 1000)"},
    {"ns", "most image samples per square pixel, N_s (default 4); bounds the bandwidth to √N_s/2"},
    {"nl", "most lens samples per pixel, N_l (default 2500)"},
    {"spectrum", "frequency samples drawn per spectrum, 16–65536 (default 1024)"},
    {"z", "depth channel of a flat input (default Z, else depth.Z)"},
    {"png", "1: also write log-scaled previews IN_density.png and IN_lenssamples.png beside the input "
            "(Fig. 12(d)(e)); any other value is the previews' path prefix"},
};

bool readOptions(const focus::Modifiers& m, focus::FrequencyOptions& options, std::string& why)
{
    options.samples.depthChannel = m.get("z");
    return m.getInt("grid", options.grid_px, &why) && m.getInt("window", options.window_px, &why)
           && m.getNumber("k", options.quality, &why) && m.getNumber("ns", options.maxImageDensity, &why)
           && m.getInt("nl", options.maxLensSamples, &why) && m.getInt("spectrum", options.spectrumSamples, &why);
}

/// Where png=… puts the previews: beside the input file for png=1 (the working folder when the image came
/// from a command), else the given prefix.
std::string previewPrefix(const std::string& png, const std::string& inputName)
{
    if (png != "1")
        return png;
    if (OIIO::Filesystem::is_regular(inputName))
        return OIIO::Filesystem::replace_extension(inputName, "");
    return "freqmap";
}

/// Writes channel `channel` of `maps` log-scaled up to `maxValue` as PREFIX_NAME.png.
bool writePreview(focus::Session& s, const OIIO::ImageBuf& maps, const char* channel, double maxValue,
                  const std::string& prefix)
{
    OIIO::ImageBuf preview;
    const std::string path = prefix + "_" + channel + ".png";
    std::string why;
    if (!focus::logToneMap(preview, maps, maps.spec().channelindex(channel), maxValue, 3.0, {}, s.nthreads))
        return s.fail("--freqmap: " + preview.geterror());
    if (!focus::writeImageAtomically(preview, path, &why))
        return s.fail("--freqmap: " + why);
    s.info("wrote " + path);
    return true;
}

bool runFreqmap(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&)
{
    focus::StackImage* top = s.top("--freqmap");
    focus::Lens lens;
    if (!top || !s.lensFor("--freqmap", *top, lens))
        return false;
    focus::FrequencyOptions options;
    focus::FrequencyStats stats;
    options.stats = &stats;
    std::string why;
    if (!readOptions(m, options, why))
        return s.fail("--freqmap: " + why);
    options.progress = s.progress("freqmap");
    auto maps = std::make_shared<OIIO::ImageBuf>();
    if (!focus::frequencyMaps(*maps, *top->buf, lens, options, {}, s.nthreads))
        return s.fail("--freqmap: " + maps->geterror());
    s.info(OIIO::Strutil::fmt::format("freqmap: {} grid pixels, {} silhouette pixels, {} occluders, {:.3f} s",
                                      stats.gridPoints, stats.silhouettes, stats.occluders, stats.seconds));
    const std::string png = m.get("png", "0");
    if (png != "0") {
        const std::string prefix = previewPrefix(png, top->name);
        if (!writePreview(s, *maps, "density", options.maxImageDensity, prefix)
            || !writePreview(s, *maps, "lenssamples", options.maxLensSamples, prefix))
            return false;
    }
    top->buf = std::move(maps);
    top->name = "freqmap(" + top->name + ")";
    return true;
}

focus::CommandRegistrar freqmapCommand{focus::Command{
    "--freqmap", "", 0,
    "Replace the top image (RGBA + depth) by its frequency maps through the --lens: bandwidth, density, "
    "lensvariance, lenssamples (Soler et al. 2009)",
    kFreqmapModifiers, runFreqmap, /*wholeFrame=*/true}};

}  // namespace
