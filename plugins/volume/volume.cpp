// --vdbdeep turns an OpenVDB fog volume (the top image, read from a
// .vdb file, or file=) into deep volume samples for that camera; --makefog writes a procedural fog volume.
// The camera --vdbdeep renders through is the session's, set by --camera (plugins/camera).
#include "focus/cli/command.h"
#include "focus/fog_shape.h"
#include "focus/volume.h"

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>

namespace {

using focus::Modifiers;
using focus::Session;
using Args = std::vector<std::string>;

bool getColour(const Modifiers& m, const std::string& key, Imath::C3f& c, std::string& why)
{
    std::vector<double> rgb{c.x, c.y, c.z};
    if (!m.getNumbers(key, 0, rgb, &why))
        return false;
    c = rgb.size() == 1 ? Imath::C3f(float(rgb[0])) : Imath::C3f(float(rgb[0]), float(rgb[1]), float(rgb[2]));
    return true;
}

bool isVdbFile(const std::string& path)
{
    return OIIO::Strutil::iequals(OIIO::Filesystem::extension(path), ".vdb");
}

/// names ← the grids modifiers name; emission and Cd by default when the file has them.
bool gridNames(const Modifiers& m, const std::string& path, uint64_t maxMemory_bytes, focus::FogGridNames& names,
               std::string& why)
{
    std::vector<std::string> inFile;
    if (!focus::listFogGrids(path, inFile, &why, maxMemory_bytes))
        return false;
    auto fallback = [&](const char* name) {
        return std::find(inFile.begin(), inFile.end(), name) != inFile.end() ? std::string(name) : std::string();
    };
    names.density = m.get("density", "density");
    names.emission = m.get("emission", fallback("emission"));
    names.colour = m.get("color", fallback("Cd"));
    return true;
}

bool getVolumeOptions(const Modifiers& m, focus::VolumeOptions& o, std::string& why)
{
    double maxAlpha = o.maxSampleAlpha;
    if (!m.getNumber("densityscale", o.densityScale, &why) || !m.getNumber("emissionscale", o.emissionScale, &why)
        || !getColour(m, "albedo", o.albedo, why) || !m.getVector("light", o.lightDirection, &why)
        || !getColour(m, "intensity", o.lightIntensity, why) || !getColour(m, "ambient", o.ambient, why)
        || !m.getNumber("step", o.step, &why) || !m.getNumber("maxalpha", maxAlpha, &why)
        || !m.getNumber("thickness", o.maxSampleThickness, &why))
        return false;
    o.maxSampleAlpha = float(maxAlpha);
    return true;
}

bool vdbDeep(Session& s, const Modifiers& m, const Args&)
{
    const std::optional<focus::VolumeCamera>& camera = s.camera;
    if (!camera)
        return s.fail("--vdbdeep needs a --camera before it (from=IMAGE, or focal=:sensor=:res=:eye=:target=)");
    std::string path = m.get("file");
    const bool fromStack = path.empty();
    if (fromStack) {
        const focus::StackImage* top = s.top("--vdbdeep");
        if (!top)
            return false;
        if (!isVdbFile(top->name))
            return s.fail("--vdbdeep: the top image (" + top->name
                          + ") was not read from a .vdb file; give the volume as an input or as file=");
        path = top->name;
    }
    focus::FogGridNames names;
    focus::FogVolume volume;
    focus::VolumeOptions options;
    std::string why;
    if (!gridNames(m, path, s.maxMemory_bytes, names, why)
        || !focus::readFogVolume(path, names, volume, &why, s.maxMemory_bytes)
        || !getVolumeOptions(m, options, why))
        return s.fail("--vdbdeep: " + why);
    options.maxMemory_bytes = s.maxMemory_bytes;
    options.progress = s.progress("vdbdeep");
    auto image = std::make_shared<OIIO::ImageBuf>();
    if (!focus::volumeToDeep(*image, volume, *camera, options, {}, s.nthreads))
        return s.fail("--vdbdeep: " + path + ": " + image->geterror());
    const auto counts = image->deepdata()->all_samples();
    s.info(OIIO::Strutil::fmt::format("{}: {} deep samples, step {}", path,
                                      std::accumulate(counts.begin(), counts.end(), size_t(0)),
                                      options.step > 0.0 ? options.step : 0.5 * volume.voxelSize));
    if (fromStack)
        s.stack.pop_back();  // the volume as OIIO read it gives way to its samples
    s.stack.push_back({image, path + " (deep)", {}});
    return true;
}

bool makeFog(Session& s, const Modifiers& m, const Args& args)
{
    focus::FogShape shape;
    std::string kind = "puff";
    Imath::V3d size = shape.halfSize * 2.0;
    int seed = 0;
    std::string why;
    if (!m.getChoice("shape", {"puff", "box"}, kind, &why) || !m.getVector("centre", shape.centre, &why)
        || !m.getVector("size", size, &why) || !m.getNumber("radius", shape.radius, &why)
        || !m.getNumber("voxel", shape.voxelSize, &why) || !m.getNumber("density", shape.density, &why)
        || !m.getInt("seed", seed, 0, std::numeric_limits<int>::max(), &why))
        return s.fail("--makefog: " + why);
    shape.kind = kind == "box" ? focus::FogShape::Kind::Box : focus::FogShape::Kind::Puff;
    shape.halfSize = size * 0.5;
    shape.seed = uint32_t(seed);
    if (!focus::writeFogShape(args.at(0), shape, &why))
        return s.fail("--makefog: " + why);
    s.info("wrote " + args.at(0));
    return true;
}

focus::CommandRegistrar vdbDeepCommand{focus::Command{
    "--vdbdeep", "", 0,
    "Ray-march an OpenVDB fog volume (the top image, read from a .vdb, or file=) into deep volume samples",
    {{"file", "the .vdb file (default: the top image's)"},
     {"density", "float grid of extinction per scene unit (default density)"},
     {"emission", "float grid of emitted radiance per scene unit (default emission, if the file has one)"},
     {"color", "vec3 grid of scattering albedo (default Cd, if the file has one; else albedo=)"},
     {"densityscale", "multiplies the density (default 1)"},
     {"emissionscale", "multiplies the emission (default 1)"},
     {"albedo", "grey or r,g,b scattering albedo without a color grid (default 1)"},
     {"light", "x,y,z: direction towards the directional light (default 0,1,-1)"},
     {"intensity", "grey or r,g,b: the light's (default 1; 0 = emission and ambient only)"},
     {"ambient", "grey or r,g,b: unshadowed light on the fog (default 0)"},
     {"step", "march step, scene units (default half a voxel)"},
     {"maxalpha", "largest alpha of a deep sample (default 0.25)"},
     {"thickness", "largest depth range of a deep sample, scene units (default 8 steps)"}},
    vdbDeep, /*wholeFrame=*/true}};

focus::CommandRegistrar makeFogCommand{focus::Command{
    "--makefog", "FILE", 1, "Write a procedural fog volume (a noisy puff or a uniform box) as an OpenVDB file",
    {{"shape", "puff (default) or box"},
     {"centre", "x,y,z (default 0,0,0)"},
     {"radius", "puff radius (default 1)"},
     {"size", "x,y,z: box edge lengths (default 2,2,2)"},
     {"voxel", "voxel edge (default 0.1)"},
     {"density", "extinction per unit: the box's, the puff core's mean (default 1)"},
     {"seed", "puff: a different puff of the same size (default 0)"}},
    makeFog, /*wholeFrame=*/false, /*writesFiles=*/true}};

}  // namespace
