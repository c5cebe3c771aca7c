#include "focus/color.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imagebufalgo_util.h>
#include <OpenImageIO/strutil.h>
#include <OpenImageIO/sysutil.h>
#include <algorithm>
#include <dlfcn.h>
#include <cstdlib>
#include <map>
#include <vector>

namespace OCIO = OCIO_NAMESPACE;

namespace focus {

struct ColorConfig::Impl {
    OCIO::ConstConfigRcPtr config;
    std::string path;
};

namespace {

/// OCIO messages can span lines; the CLI reports one line per problem.
std::string oneLine(const std::string& message)
{
    std::string line = message;
    std::replace(line.begin(), line.end(), '\n', ' ');
    return std::string(OIIO::Strutil::trimmed_whitespace(line));
}

/// The channels of one colour layer ("", "diffuse", ...): R, G, B and the alpha that premultiplies them.
struct ColorLayer {
    int r = -1, g = -1, b = -1;
    int alpha = -1;
};

/// Splits "diffuse.R" into ("diffuse", "R") and "R" into ("", "R").
std::pair<std::string, std::string> splitChannelName(const std::string& channel)
{
    size_t dot = channel.rfind('.');
    if (dot == std::string::npos)
        return {"", channel};
    return {channel.substr(0, dot), channel.substr(dot + 1)};
}

/// A layer's alpha is its own "layer.A", else the image's alpha (AOVs share the beauty's coverage).
int layerAlpha(const OIIO::ImageSpec& spec, const std::string& layer)
{
    int own = spec.channelindex(layer.empty() ? "A" : layer + ".A");
    return own >= 0 ? own : spec.alpha_channel;
}

/// The layers holding R, G and B. Every other channel (A, Z, depth.*, id, ...) is data and is left alone.
/// A layer with only some of R, G, B is an error: a colour transform mixes all three.
bool findColorLayers(const OIIO::ImageSpec& spec, std::vector<ColorLayer>& layers, std::string* error)
{
    std::map<std::string, ColorLayer> byName;
    for (int c = 0; c < spec.nchannels; ++c) {
        auto [layer, component] = splitChannelName(spec.channel_name(c));
        int* slot = component == "R" ? &byName[layer].r
                    : component == "G" ? &byName[layer].g
                    : component == "B" ? &byName[layer].b
                                       : nullptr;
        if (slot)
            *slot = c;
    }
    for (auto& [name, layer] : byName) {
        if (layer.r < 0 || layer.g < 0 || layer.b < 0) {
            *error = "channel layer '" + (name.empty() ? std::string("(main)") : name)
                     + "' has some but not all of R, G, B, and a colour transform needs all three";
            return false;
        }
        layer.alpha = layerAlpha(spec, name);
        layers.push_back(layer);
    }
    return true;
}

/// Converts one row of one layer in place: gathered into packed RGB, unpremultiplied where alpha > 0 (a colour
/// transform applies to the colour of the surface, not to its coverage), transformed, premultiplied again.
void convertRow(float* row, int width, int pixelStride, const ColorLayer& layer, const OCIO::CPUProcessor& cpu,
                std::vector<float>& rgb)
{
    rgb.resize(size_t(width) * 3);
    for (int x = 0; x < width; ++x) {
        const float* p = row + size_t(x) * pixelStride;
        float alpha = layer.alpha >= 0 ? p[layer.alpha] : 1.0f;
        float unpremultiply = alpha > 0.0f ? 1.0f / alpha : 1.0f;
        rgb[3 * x + 0] = p[layer.r] * unpremultiply;
        rgb[3 * x + 1] = p[layer.g] * unpremultiply;
        rgb[3 * x + 2] = p[layer.b] * unpremultiply;
    }
    OCIO::PackedImageDesc desc(rgb.data(), width, 1, 3);
    cpu.apply(desc);
    for (int x = 0; x < width; ++x) {
        float* p = row + size_t(x) * pixelStride;
        float alpha = layer.alpha >= 0 ? p[layer.alpha] : 1.0f;
        float premultiply = alpha > 0.0f ? alpha : 1.0f;
        p[layer.r] = rgb[3 * x + 0] * premultiply;
        p[layer.g] = rgb[3 * x + 1] * premultiply;
        p[layer.b] = rgb[3 * x + 2] * premultiply;
    }
}

bool layerInRoi(const ColorLayer& layer, const OIIO::ROI& roi)
{
    return std::min({layer.r, layer.g, layer.b}) >= roi.chbegin && std::max({layer.r, layer.g, layer.b}) < roi.chend;
}

/// Applies `cpu` to the colour layers of a local float image, in parallel over rows.
void convertLayers(OIIO::ImageBuf& image, const std::vector<ColorLayer>& layers, const OCIO::CPUProcessor& cpu,
                   OIIO::ROI roi, int nthreads)
{
    int pixelStride = int(image.pixel_stride() / sizeof(float));
    OIIO::ImageBufAlgo::parallel_image(roi, OIIO::paropt(nthreads), [&](OIIO::ROI part) {
        std::vector<float> rgb;
        for (int z = part.zbegin; z < part.zend; ++z)
            for (int y = part.ybegin; y < part.yend; ++y) {
                auto* row = static_cast<float*>(image.pixeladdr(part.xbegin, y, z));
                for (const ColorLayer& layer : layers)
                    if (layerInRoi(layer, part))
                        convertRow(row, part.width(), pixelStride, layer, cpu, rgb);
            }
    });
}

/// dst ← src as local float pixels over roi. In place, dst is replaced by a float copy unless it already is one.
bool copyAsFloat(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, OIIO::ROI roi, int nthreads)
{
    if (&dst != &src)
        return OIIO::ImageBufAlgo::copy(dst, src, OIIO::TypeFloat, roi, nthreads);
    if (dst.localpixels() && dst.spec().format == OIIO::TypeFloat)
        return true;
    OIIO::ImageBuf floatCopy;
    if (!OIIO::ImageBufAlgo::copy(floatCopy, src, OIIO::TypeFloat, {}, nthreads)) {
        dst.errorfmt("{}", floatCopy.geterror());
        return false;
    }
    dst = std::move(floatCopy);
    return true;
}

std::string knownColorSpaces(const OCIO::Config& config)
{
    std::vector<std::string> names;
    for (int i = 0; i < config.getNumColorSpaces(); ++i)
        names.emplace_back(config.getColorSpaceNameByIndex(i));
    for (int i = 0; i < config.getNumRoles(); ++i)
        names.emplace_back(config.getRoleName(i));
    return OIIO::Strutil::join(names, ", ");
}

/// The folder of the file this library was loaded from (the program's, when it is linked in statically).
std::string libraryDir()
{
    Dl_info info;
    if (dladdr(reinterpret_cast<const void*>(&libraryDir), &info) && info.dli_fname && *info.dli_fname)
        return OIIO::Filesystem::parent_path(info.dli_fname);
    return OIIO::Filesystem::parent_path(OIIO::Sysutil::this_program_path());
}

/// Where the shipped config lies relative to the library, so that a build tree or an install tree works wherever
/// it is moved: <libdir>/FOCUS_DATADIR_FROM_LIBDIR/focus/configs once installed (the build sets it: "../share"
/// from <prefix>/lib, "../../share" from <prefix>/lib/<multiarch>), <build>/share/focus/configs in the build tree.
std::vector<std::string> bundledConfigCandidates()
{
    const std::string dir = libraryDir();
    return {dir + "/" FOCUS_DATADIR_FROM_LIBDIR "/focus/configs/focus.ocio", dir + "/share/focus/configs/focus.ocio"};
}

}  // namespace

ColorConfig::ColorConfig(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ColorConfig::~ColorConfig() = default;

std::string ColorConfig::bundledConfigPath()
{
    for (const std::string& candidate : bundledConfigCandidates())
        if (OIIO::Filesystem::is_regular(candidate))
            return candidate;
    return "";
}

std::shared_ptr<const ColorConfig> ColorConfig::load(const std::string& path, std::string* error)
{
    const char* ocioEnv = std::getenv("OCIO");
    std::string file = !path.empty() ? path : (ocioEnv && *ocioEnv) ? ocioEnv : bundledConfigPath();
    if (file.empty()) {
        *error = "no colour config: $OCIO is unset and focus.ocio is in none of "
                 + OIIO::Strutil::join(bundledConfigCandidates(), ", ");
        return nullptr;
    }
    if (!OIIO::Filesystem::is_regular(file)) {
        *error = "cannot read colour config '" + file + "': no such file";
        return nullptr;
    }
    auto impl = std::make_unique<Impl>();
    impl->path = file;
    try {
        impl->config = OCIO::Config::CreateFromFile(file.c_str());
        impl->config->validate();
    } catch (const OCIO::Exception& e) {
        *error = "cannot load colour config '" + file + "': " + oneLine(e.what());
        return nullptr;
    }
    return std::shared_ptr<const ColorConfig>(new ColorConfig(std::move(impl)));
}

const std::string& ColorConfig::path() const { return impl_->path; }

std::string ColorConfig::resolve(const std::string& nameOrRole) const
{
    if (nameOrRole.empty())
        return "";
    OCIO::ConstColorSpaceRcPtr space = impl_->config->getColorSpace(nameOrRole.c_str());
    return space ? space->getName() : "";
}

namespace {

/// The CPU processor taking `source` to `target`; null when the transform does nothing (same space, data).
bool findProcessor(const OCIO::Config& config, const std::string& source, const std::string& target,
                   OCIO::ConstCPUProcessorRcPtr& cpu, std::string* error)
{
    if (source == target)
        return true;
    try {
        OCIO::ConstProcessorRcPtr processor = config.getProcessor(source.c_str(), target.c_str());
        if (!processor->isNoOp())
            cpu = processor->getDefaultCPUProcessor();
        return true;
    } catch (const OCIO::Exception& e) {
        *error = "cannot convert '" + source + "' to '" + target + "': " + oneLine(e.what());
        return false;
    }
}

}  // namespace

bool ColorConfig::convert(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const std::string& from,
                          const std::string& to, OIIO::ROI roi, int nthreads) const
{
    std::string source = resolve(from), target = resolve(to);
    if (source.empty() || target.empty()) {
        dst.errorfmt("unknown colour space '{}' in '{}'; known: {}", source.empty() ? from : to, impl_->path,
                     knownColorSpaces(*impl_->config));
        return false;
    }
    if (src.deep()) {
        dst.errorfmt("colour conversion of deep images is not supported");
        return false;
    }
    OCIO::ConstCPUProcessorRcPtr cpu;
    std::vector<ColorLayer> layers;
    std::string error;
    if (!findProcessor(*impl_->config, source, target, cpu, &error)
        || (cpu && !findColorLayers(src.spec(), layers, &error))) {
        dst.errorfmt("{}", error);
        return false;
    }
    if (!copyAsFloat(dst, src, roi, nthreads))
        return false;
    dst.specmod().attribute("oiio:ColorSpace", target);
    if (cpu)
        convertLayers(dst, layers, *cpu, roi.defined() ? OIIO::roi_intersection(roi, dst.roi()) : dst.roi(),
                      nthreads);
    return true;
}

namespace {

/// Names that sRGB-encoded Rec.709 goes by in this config and in the common studio (ACES) configs.
std::string srgbColorSpace(const ColorConfig& config)
{
    for (const char* name : {"srgb", "srgb_tx", "sRGB - Texture", "Utility - sRGB - Texture"}) {
        std::string found = config.resolve(name);
        if (!found.empty())
            return found;
    }
    return "srgb";  // unknown here too: the conversion's error then names it and lists what the config has
}

}  // namespace

// `spec` must be the file's own (ImageBuf::nativespec() after a read converted to float): its tag and pixel
// format carry everything the file says, so the name itself is not consulted.
std::string defaultColorSpaceForFile(const std::string& /*filename*/, const OIIO::ImageSpec& spec,
                                     const ColorConfig& config)
{
    std::string tagged = config.resolve(spec.get_string_attribute("oiio:ColorSpace"));
    if (!tagged.empty())
        return tagged;
    if (spec.format.is_floating_point()) {
        std::string linear = config.resolve("scene_linear");
        return linear.empty() ? "scene_linear" : linear;
    }
    return srgbColorSpace(config);
}

}  // namespace focus
