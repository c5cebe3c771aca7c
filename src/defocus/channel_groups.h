// Which channels the focus processor spreads, and under which wavelength: one PSF bank and one eq. 22
// denominator per wavelength (the paper keeps one denominator common to its three primaries).
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <vector>

#include "focus/data_channels.h"

namespace focus::detail {

struct WavelengthGroup {
    double wavelength_nm = 0.0;
    std::vector<int> channels;
};

/// The channels of `spec` to spread (all but the depth channel and the `data` ones), grouped by wavelength:
/// with three channelWavelengths_nm, R, G and B (also as layer.R, …) take them in that order and every other
/// channel takes defaultWavelength_nm; with none, one group of defaultWavelength_nm. Groups appear in the
/// order of their first channel; none when nothing is to be spread.
std::vector<WavelengthGroup> groupChannelsByWavelength(const OIIO::ImageSpec& spec, int depthChannel,
                                                       const DataChannels& data,
                                                       const std::vector<double>& channelWavelengths_nm,
                                                       double defaultWavelength_nm);

/// Per channel of the first `count` channels of `spec`, the alpha channel that attenuates it when samples
/// composite: itself for an alpha (A, AR, AG, AB, also as layer.A…), layer.AX for layer.X when there is one (AR
/// for R), else `mainAlpha` — OpenEXR's rule for deep channels, as OIIO's DeepData applies it.
std::vector<int> alphaChannels(const OIIO::ImageSpec& spec, int count, int mainAlpha);

/// Indices of the channels carried through unchanged: the depth channel and the `data` ones.
std::vector<int> dataChannels(const OIIO::ImageSpec& spec, int depthChannel, const DataChannels& data);

}  // namespace focus::detail
