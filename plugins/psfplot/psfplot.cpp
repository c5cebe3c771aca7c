// --psfplot pushes a plot of the defocused diffraction pattern I(u, v)/I0 against v, one curve per u (Fig. 7).
#include <cmath>
#include <cstdlib>

#include <OpenImageIO/strutil.h>

#include "focus/cli/command.h"
#include "focus/cli/psf_plot.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Fig. 7's curves: u = 0, π, …, 6π.
std::vector<double> figureSevenU()
{
    std::vector<double> u;
    for (int k = 0; k <= 6; ++k)
        u.push_back(k * kPi);
    return u;
}

/// Parses "0,3.14,6.28"; false with *why naming the item that is not a number.
bool parseNumberList(const std::string& text, std::vector<double>& values, std::string& why)
{
    values.clear();
    for (const std::string& item : OIIO::Strutil::splits(text, ",")) {
        char* end = nullptr;
        const double value = std::strtod(item.c_str(), &end);
        if (item.empty() || *end != '\0' || !std::isfinite(value)) {
            why = "u=" + text + ": '" + item + "' is not a number";
            return false;
        }
        values.push_back(value);
    }
    return true;
}

bool pushPsfPlot(focus::Session& s, const focus::Modifiers& m, const std::vector<std::string>&)
{
    std::vector<double> u = figureSevenU();
    double vmax = 6.0 * kPi;
    int width = 800, height = 500;
    std::string why;
    if ((m.has("u") && !parseNumberList(m.get("u"), u, why)) || !m.getNumber("vmax", vmax, &why)
        || !m.getInt("width", width, 1, focus::kMostImageSide_px, &why)
        || !m.getInt("height", height, 1, focus::kMostImageSide_px, &why))
        return s.fail("--psfplot: " + why);
    auto buf = std::make_shared<OIIO::ImageBuf>();
    if (!focus::plotLommelProfiles(*buf, u, vmax, width, height, s.maxMemory_bytes))
        return s.fail("--psfplot: " + buf->geterror());
    s.stack.push_back({buf, "psfplot", {}});
    return true;
}

focus::CommandRegistrar psfPlotCommand{focus::Command{
    "--psfplot", "", 0, "Push a plot of the diffraction pattern I(u,v)/I0 against v, one curve per u (Fig. 7)",
    {{"u", "comma-separated defocus values u, 1 to 32 of them (default 0,pi,2pi,...,6pi)"},
     {"vmax", "right end of the v axis, in (0, 1000] (default 6pi = 18.85)"},
     {"width", "pixels, at most 16384 (default 800)"},
     {"height", "pixels, at most 16384 (default 500)"}},
    pushPsfPlot}};

}  // namespace
