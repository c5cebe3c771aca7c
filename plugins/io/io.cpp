// -i reads an image onto the stack (converted to scene-linear), -o writes the top (encoded for its file type),
// --info describes the top, --ch selects, reorders, renames or fills channels with oiiotool's syntax.
#include "focus/color.h"
#include "focus/cli/command.h"
#include "focus/image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/strutil.h>

#include <cstdlib>
#include <ctime>
#include <limits>
#include <ostream>

namespace {

using focus::Command;
using focus::CommandRegistrar;
using focus::Modifiers;
using focus::Session;
using Args = std::vector<std::string>;

/// Formats that hold any channel set in float; everything else gets R, G, B (and A) encoded for display.
bool holdsSceneLinear(const std::string& path)
{
    const std::string ext = OIIO::Strutil::lower(OIIO::Filesystem::extension(path));
    return ext == ".exr" || ext == ".hdr" || ext == ".pfm" || ext == ".sxr" || ext == ".mxr";
}

bool convertInPlace(Session& s, OIIO::ImageBuf& buf, const std::string& from, const std::string& to,
                    const std::string& what)
{
    const focus::ColorConfig* config = s.colorConfig();
    if (!config)
        return false;
    if (config->resolve(from) == config->resolve(to))
        return true;
    OIIO::ImageBuf converted;
    if (!config->convert(converted, buf, from, to, {}, s.nthreads))
        return s.fail(what + ": " + converted.geterror());
    buf = std::move(converted);
    return true;
}

bool readInput(Session& s, const Modifiers& m, const Args& args)
{
    const std::string& path = args.at(0);
    int subimage = 0;
    std::string why;
    if (!m.getInt("subimage", subimage, 0, std::numeric_limits<int>::max(), &why))
        return s.fail("-i " + path + ": " + why);
    auto buf = std::make_shared<OIIO::ImageBuf>();
    if (!focus::readImage(path, *buf, &why, subimage, s.maxMemory_bytes))
        return s.fail(why);
    const focus::ColorConfig* config = s.colorConfig();
    if (!config)
        return false;
    std::string from = m.get("colorspace", s.inputColorSpace);
    s.inputColorSpace.clear();
    if (from.empty())
        from = focus::defaultColorSpaceForFile(path, buf->nativespec(), *config);  // the file's own format and tag
    if (!convertInPlace(s, *buf, from, "scene_linear", path))
        return false;
    s.info("read " + path + " (" + from + " -> scene_linear)");
    s.stack.push_back({buf, path, focus::channelTypesOf(buf->nativespec())});
    return true;
}

/// R, G, B and A by name, for formats that cannot carry depth and data channels.
bool selectDisplayChannels(Session& s, OIIO::ImageBuf& buf, const std::string& path)
{
    const OIIO::ImageSpec& spec = buf.spec();
    std::vector<int> order;
    for (const char* name : {"R", "G", "B", "A"})
        if (int c = spec.channelindex(name); c >= 0)
            order.push_back(c);
    if (order.empty())
        return true;  // no named colour: write what there is and let the format decide
    OIIO::ImageBuf selected;
    if (!OIIO::ImageBufAlgo::channels(selected, buf, int(order.size()), order))
        return s.fail(path + ": " + selected.geterror());
    buf = std::move(selected);
    return true;
}

/// The OpenEXR writer dates a file that carries no DateTime with the clock, so two runs of one job would differ
/// in that header alone; with SOURCE_DATE_EPOCH set (the reproducible-builds convention) they do not.
void dateReproducibly(OIIO::ImageSpec& spec)
{
    const char* epoch = std::getenv("SOURCE_DATE_EPOCH");
    if (!epoch || spec.find_attribute("DateTime"))
        return;
    const std::time_t seconds = std::time_t(std::strtoll(epoch, nullptr, 10));
    std::tm utc{};
    char text[32];
    if (gmtime_r(&seconds, &utc) && std::strftime(text, sizeof(text), "%Y:%m:%d %H:%M:%S", &utc))
        spec.attribute("DateTime", text);
}

/// Who made the file, as oiiotool records it: Software, and the command line appended to ImageHistory.
void recordSoftware(const Session& s, OIIO::ImageSpec& spec)
{
    if (!s.softwareAttributes)
        return;
    spec.attribute("Software", "focustool " PROJECT_VERSION_STRING);
    if (s.commandLine.empty())
        return;
    const std::string history = spec.get_string_attribute("ImageHistory");
    spec.attribute("ImageHistory", history.empty() ? s.commandLine : history + "\n" + s.commandLine);
}

bool writeOutput(Session& s, const Modifiers& m, const Args& args)
{
    const std::string& path = args.at(0);
    focus::StackImage* top = s.top("-o");
    if (!top)
        return false;
    OIIO::ImageBuf out = *top->buf;
    recordSoftware(s, out.specmod());
    dateReproducibly(out.specmod());
    std::string to = m.get("colorspace", s.outputColorSpace);
    s.outputColorSpace.clear();
    if (!holdsSceneLinear(path) && !selectDisplayChannels(s, out, path))
        return false;
    if (to.empty())
        to = holdsSceneLinear(path) ? "scene_linear" : "srgb";
    if (!convertInPlace(s, out, "scene_linear", to, path))
        return false;
    std::string why;
    if (!focus::writeImageAtomically(out, path, &why, m.get("type"), &top->fileTypes))
        return s.fail(why);
    s.info("wrote " + path + " (" + to + ")");
    return true;
}

/// "640 x 480 at (-32, -32)": a window's size and where its first pixel lies.
std::string windowText(const OIIO::ROI& window)
{
    return OIIO::Strutil::fmt::format("{} x {} at ({}, {})", window.width(), window.height(), window.xbegin,
                                      window.ybegin);
}

bool printInfo(Session& s, const Modifiers&, const Args&)
{
    focus::StackImage* top = s.top("--info");
    if (!top)
        return false;
    const OIIO::ImageSpec& spec = top->buf->spec();
    s.out << top->name << " : " << spec.width << " x " << spec.height << ", " << spec.nchannels << " channel"
          << (spec.nchannels == 1 ? "" : "s") << ", " << (top->buf->deep() ? "deep " : "")
          << top->buf->file_format_name() << "\n";
    s.out << "    channels: " << OIIO::Strutil::join(spec.channelnames, ", ") << "\n";
    if (spec.x || spec.y || spec.full_x || spec.full_y || spec.full_width != spec.width
        || spec.full_height != spec.height)
        s.out << "    data window: " << windowText(spec.roi()) << "; display window: " << windowText(spec.roi_full())
              << "\n";
    for (const auto& attr : spec.extra_attribs)
        if (s.verbosity >= 2 || attr.name() == "focus" || attr.name() == "aperture"
            || OIIO::Strutil::starts_with(attr.name(), "worldTo"))
            s.out << "    " << attr.name() << ": " << spec.metadata_val(attr, true) << "\n";
    return true;
}

/// One entry of oiiotool's --ch list: "R", "2", "R=full.Combined.R" (rename), "A=1.0" (fill).
bool parseChannelEntry(const OIIO::ImageSpec& spec, const std::string& entry, int& index, float& fill,
                       std::string& newName)
{
    std::string source = entry;
    newName = entry;
    if (size_t eq = entry.find('='); eq != std::string::npos) {
        newName = entry.substr(0, eq);
        source = entry.substr(eq + 1);
    }
    index = spec.channelindex(source);
    fill = 0.0f;
    if (index >= 0)
        return true;
    OIIO::string_view sv(source);
    float value = 0.0f;
    if (OIIO::Strutil::parse_float(sv, value) && sv.empty()) {
        if (source.find('.') == std::string::npos && newName == entry && value >= 0 && value < spec.nchannels) {
            index = int(value);  // a bare index names an existing channel
            newName = spec.channelnames[size_t(index)];
        } else
            fill = value;  // a constant fills a new channel
        return true;
    }
    return false;
}

bool selectChannels(Session& s, const Modifiers&, const Args& args)
{
    focus::StackImage* top = s.top("--ch");
    if (!top)
        return false;
    const OIIO::ImageSpec& spec = top->buf->spec();
    std::vector<int> order;
    std::vector<float> fills;
    std::vector<std::string> names;
    for (const std::string& entry : OIIO::Strutil::splits(args.at(0), ",")) {
        int index;
        float fill;
        std::string name;
        if (!parseChannelEntry(spec, entry, index, fill, name))
            return s.fail("--ch: " + top->name + " has no channel '" + entry + "' (it has "
                          + OIIO::Strutil::join(spec.channelnames, ", ") + ")");
        order.push_back(index);
        fills.push_back(fill);
        names.push_back(name);
    }
    auto result = std::make_shared<OIIO::ImageBuf>();
    if (!OIIO::ImageBufAlgo::channels(*result, *top->buf, int(order.size()), order, fills, names))
        return s.fail("--ch: " + result->geterror());
    top->buf = result;
    return true;
}

CommandRegistrar readCommand{Command{"-i", "FILE", 1, "Read an image onto the stack (converted to scene-linear)",
                                     {{"subimage", "subimage or part to read (default 0)"},
                                      {"colorspace", "colour space the file is encoded in (as --iscolorspace)"}},
                                     readInput}};
CommandRegistrar writeCommand{
    Command{"-o", "FILE", 1, "Write the top image (atomically: temporary file, then rename)",
            {{"type", "pixel data type of every channel: half, float, uint8, uint16 (EXR default: each channel "
                      "as its input stored it, else half for light and float for depth and data)"},
             {"colorspace", "encode for this colour space (as --tocolorspace)"}},
            writeOutput, /*wholeFrame=*/false, /*writesFiles=*/true}};
CommandRegistrar infoCommand{Command{"--info", "", 0, "Print the top image's size, channels and camera", {}, printInfo}};
CommandRegistrar channelsCommand{Command{"--ch", "CHANNELS", 1,
                                         "Select, reorder, rename (R=full.Combined.R) or fill (A=1) channels", {},
                                         selectChannels}};

}  // namespace
