// What both focus processors (eq. 22 and the layered one) share: the output's spec and region, the banks of
// PSF tables over the image's range of circles of confusion, where the result is written, and the channels
// carried through from the pinhole samples.
#pragma once
#include <OpenImageIO/imagebuf.h>

#include <string>
#include <vector>

#include "defocus/scatter.h"
#include "focus/defocus.h"

namespace focus::detail {

/// The input's spec with every size and origin divided by s, in float; false with *error when one is not a
/// multiple of s.
bool outputSpec(const OIIO::ImageSpec& in, int s, OIIO::ImageSpec& out, std::string* error);

/// True when buf's pixels are local, float and contiguous: they can be read or written in place.
bool hasFloatPixels(const OIIO::ImageBuf& buf);

/// field ← src's pixels as samples: src's own pixels when they are float in memory, else a float copy.
bool readSamples(const OIIO::ImageBuf& src, int supersample, SampleField& field, std::string* error);

struct Banks {
    std::vector<PsfBank> banks;
    std::vector<ChannelGroup> groups;
};

/// One bank per wavelength group of `spec`'s spread channels (all but depthChannel and the data channels),
/// covering CoC radii [minRadius_px, maxRadius_px] (Fig. 10), or only the radii of `served` within it (see
/// PsfBank::build). `outputWidth_px`: the tables are in output pixels.
bool buildBanks(const OIIO::ImageSpec& spec, int depthChannel, int outputWidth_px, const Lens& lens,
                const DefocusOptions& options, double minRadius_px, double maxRadius_px,
                const CocRadiusSet* served, int nthreads, Banks& banks, std::string* error);

/// A circle wider than the frame's diagonal spreads each sample thinly over all of it and needs tables of
/// billions of entries: almost always depth in other units than the lens's. False with *error then.
bool checkCocSize(double maxRadius_px, const OIIO::ImageSpec& outSpec, const Lens& lens, std::string* error);

/// dst ready to receive the region: allocated from outSpec when empty (uninitialised pixels when the region
/// covers it all, since every channel of every pixel is then written), else checked to hold the region.
bool prepareDestination(OIIO::ImageBuf& dst, const OIIO::ImageSpec& outSpec, const OIIO::ROI& region);

/// Where a processor writes: straight into dst when its pixels are float in memory and are not `input` (dst
/// may be src), else into `staging`, copied into dst afterwards.
OutputPixels outputPixels(OIIO::ImageBuf& dst, const OIIO::ROI& region, const void* input,
                          std::vector<float>& staging);

/// The output pixels to compute: `roi` within `window` (empty when they do not meet), all of outSpec's channels.
OIIO::ROI outputRegion(const OIIO::ROI& roi, const OIIO::ROI& window, const OIIO::ImageSpec& outSpec);

/// Data channels of each output pixel of `region` from the input sample nearest its centre
/// (input x = s·j + (s − 1)/2); pixels whose sample lies outside the field get 0, and +inf for depth.
void passThroughDataChannels(const SampleField& field, const OIIO::ROI& region, const std::vector<int>& channels,
                             int depthChannel, const OutputPixels& out, int nthreads);

/// The bank figures of `stats`.
void recordBankStats(const Banks& banks, DefocusStats& stats);

}  // namespace focus::detail
