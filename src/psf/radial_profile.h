// A radially symmetric PSF integrated over concentric shells: the two moments of each shell that the pixel
// integration of eq. 23 needs, so that rings far finer than a pixel are integrated, never point-sampled.
#pragma once
#include <functional>
#include <vector>

#include "math/gauss_legendre.h"

namespace focus::detail {

/// Shell k spans [k, k + 1] · step_px; with t ∈ [0, 1] the position across it, mean[k] = ∫₀¹ I dt and
/// tilt[k] = ∫₀¹ I (t − ½) dt. Zero beyond the last shell.
struct RadialProfile {
    double step_px = 1.0;
    std::vector<double> mean, tilt;

    size_t shells() const { return mean.size(); }
};

/// intensity[i] ← I at the nodes of the profile's rule mapped onto the panel [r0_px, r1_px]. Called for
/// consecutive panels of equal width from r = 0 outward, so a source may carry state from one to the next.
using PanelIntensity = std::function<void(double r0_px, double r1_px, double* intensity)>;

/// Widths of a profile's shells and of the panels its rule integrates: shells of equal width at most
/// maxShell_px out to support_px, each cut into equal panels at most maxPanel_px wide.
struct ShellLayout {
    double support_px, maxShell_px, maxPanel_px;
};

/// The width of every panel of `layout`.
double panelWidth_px(const ShellLayout& layout);

/// The profile of the intensity that `panel` gives at `rule`'s nodes, by `rule` on every panel.
RadialProfile profileFromPanels(const PanelIntensity& panel, const GaussLegendre& rule, const ShellLayout& layout);

/// The same for an intensity known at any radius.
RadialProfile profileFromPoints(const std::function<double(double r_px)>& intensity, const GaussLegendre& rule,
                                const ShellLayout& layout);

}  // namespace focus::detail
