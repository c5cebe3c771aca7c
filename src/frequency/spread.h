// Where in a spectrum's window the lens variance lies: the pinhole image's own spread over each pixel's circle
// of confusion. The local spectrum (§3.4.2, Parseval) predicts the variance its window holds on average, while
// the variance of one pixel's lens rays is that of the texture under its own CoC disc, which a window of fine,
// uneven texture spreads unevenly: the pixels over its busy parts see more than the window's mean.
#pragma once
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "frequency/input.h"
#include "frequency/spectrum.h"
#include "util/roi_index.h"

namespace focus::detail {

/// Per pixel of `box` (data-window pixels of `surfaces`), the variance over its CoC disc, mean over the colour
/// channels, of the bilinear reconstruction of the colour, from the disc's points that lie on the pixel's own
/// layer: what the lens sees of a surface whose texture the pixels resolve. Blind to what the pixels' means hide
/// (a light smaller than a pixel), so it may raise a prediction, never lower one.
class LensSpread {
public:
    LensSpread(const VisibleSurfaces& surfaces, const OIIO::ROI& box, int nthreads);

    /// The spread at (x, y), inside the box.
    double at(int x, int y) const
    {
        return spread_[pixelIndex(box_, x, y)];
    }

    /// Its Hann-weighted mean over the window centred at (x, y) as a surface spectrum takes it: over the pixels
    /// inside the box of the layer of CoC `coc_px`.
    double windowMean(const VisibleSurfaces& surfaces, const SpectrumWindow& window, int x, int y,
                      double coc_px) const;

    /// How much more than its window's mean `windowMean` the pixel (x, y) holds, 1 to kMostRaise: the factor its
    /// predicted variance is raised by.
    double raise(int x, int y, double windowMean) const;

    /// The most a pixel's variance is raised, as measured (§4.1 on the three sample scenes at 112–192 px): with
    /// 1.5 the bound holds at 97.0 % of the pixels or more at every size, where the spectra alone fell to 89.7 %;
    /// 2 bounds a point more for ~10 % on the median over-prediction.
    static constexpr double kMostRaise = 1.5;

private:
    OIIO::ROI box_;
    std::vector<float> spread_;
};

}  // namespace focus::detail
