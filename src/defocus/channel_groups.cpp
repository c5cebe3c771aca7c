#include "defocus/channel_groups.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>

#include "focus/defocus.h"

namespace focus::detail {

namespace {

/// 0, 1, 2 for a red, green or blue channel ("R", "diffuse.G", …); −1 otherwise.
int primaryIndex(const std::string& name)
{
    const std::string last = name.substr(name.rfind('.') + 1);
    return last == "R" ? 0 : last == "G" ? 1 : last == "B" ? 2 : -1;
}

bool isCarried(const OIIO::ImageSpec& spec, int channel, int depthChannel, const DataChannels& data)
{
    return channel == depthChannel || data.contains(spec.channel_name(channel));
}

}  // namespace

std::vector<WavelengthGroup> groupChannelsByWavelength(const OIIO::ImageSpec& spec, int depthChannel,
                                                       const DataChannels& data,
                                                       const std::vector<double>& channelWavelengths_nm,
                                                       double defaultWavelength_nm)
{
    std::vector<WavelengthGroup> groups;
    for (int c = 0; c < spec.nchannels; ++c) {
        if (isCarried(spec, c, depthChannel, data))
            continue;
        const int primary = channelWavelengths_nm.empty() ? -1 : primaryIndex(spec.channel_name(c));
        const double wavelength_nm = primary >= 0 ? channelWavelengths_nm[size_t(primary)] : defaultWavelength_nm;
        auto same = [&](const WavelengthGroup& g) { return g.wavelength_nm == wavelength_nm; };
        auto it = std::find_if(groups.begin(), groups.end(), same);
        if (it == groups.end())
            it = groups.insert(groups.end(), WavelengthGroup{wavelength_nm, {}});
        it->channels.push_back(c);
    }
    return groups;
}

std::vector<int> alphaChannels(const OIIO::ImageSpec& spec, int count, int mainAlpha)
{
    std::vector<int> alphaOf(size_t(count), mainAlpha);
    for (int c = 0; c < count; ++c) {
        const std::string& name = spec.channel_name(c);
        const size_t dot = name.rfind('.');
        const std::string prefix = dot == std::string::npos ? "" : name.substr(0, dot + 1);
        const std::string last = name.substr(prefix.size());
        if (last == "A" || last == "AR" || last == "AG" || last == "AB") {
            alphaOf[size_t(c)] = c;
            continue;
        }
        const int own = spec.channelindex(prefix + "A" + last);
        if (own >= 0 && own < count)
            alphaOf[size_t(c)] = own;
    }
    return alphaOf;
}

std::vector<int> dataChannels(const OIIO::ImageSpec& spec, int depthChannel, const DataChannels& data)
{
    std::vector<int> carried;
    for (int c = 0; c < spec.nchannels; ++c)
        if (isCarried(spec, c, depthChannel, data))
            carried.push_back(c);
    return carried;
}

}  // namespace focus::detail
