// Colour management with OpenColorIO: everything is accumulated in the config's scene_linear role.
#pragma once
#include <memory>
#include <string>

#include <OpenImageIO/imagebuf.h>

namespace focus {

class ColorConfig {
public:
    /// Loads `path`; an empty path means $OCIO when set, else the config shipped in configs/.
    /// Returns nullptr with a one-line *error naming the file when it cannot be loaded.
    static std::shared_ptr<const ColorConfig> load(const std::string& path, std::string* error);

    /// The shipped config (configs/focus.ocio), looked for beside the library: share/focus/configs/ next to its
    /// folder once installed, or inside it in the build tree. Empty when neither holds it.
    static std::string bundledConfigPath();

    const std::string& path() const;

    /// Canonical colour space name for a name, alias or role ("scene_linear", "srgb", ...); empty if unknown.
    std::string resolve(const std::string& nameOrRole) const;

    /// dst ← src with colour channels (R, G, B and their layer.R/G/B forms) converted from `from` to `to`.
    /// Premultiplied colour is unpremultiplied by alpha for the transform and premultiplied again. Alpha,
    /// depth and other data channels are copied unchanged. Errors go to dst.errorfmt().
    bool convert(OIIO::ImageBuf& dst, const OIIO::ImageBuf& src, const std::string& from, const std::string& to,
                 OIIO::ROI roi = {}, int nthreads = 0) const;

    ~ColorConfig();
    struct Impl;

private:
    explicit ColorConfig(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

/// Colour space a file's pixels are encoded in when the user does not say: the file's oiio:ColorSpace
/// attribute when it names one the config knows, else by format: 8/16-bit integer formats (PNG, JPEG, TIFF,
/// …) "srgb", float formats (EXR, HDR) "scene_linear".
std::string defaultColorSpaceForFile(const std::string& filename, const OIIO::ImageSpec& spec,
                                     const ColorConfig& config);

}  // namespace focus
