#include "detail/radial_profile.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {
namespace {

size_t equalPartsAtMost(double length, double maxPart)
{
    return size_t(std::max(1.0, std::ceil(length / maxPart)));
}

}  // namespace

RadialProfile profileFromPanels(const PanelIntensity& panel, const GaussLegendre& rule, const ShellLayout& layout)
{
    RadialProfile profile;
    const size_t shells = equalPartsAtMost(layout.support_px, layout.maxShell_px);
    profile.step_px = layout.support_px / double(shells);
    const size_t panelsPerShell = equalPartsAtMost(profile.step_px, layout.maxPanel_px);
    // Panel j spans [j, j + 1] · panelWidth: computed from j alone, each panel starts where the last ended.
    const double panelWidth_px = profile.step_px / double(panelsPerShell);
    profile.mean.assign(shells, 0.0);
    profile.tilt.assign(shells, 0.0);
    std::vector<double> intensity(size_t(rule.points()));
    for (size_t j = 0; j < shells * panelsPerShell; ++j) {
        panel(double(j) * panelWidth_px, double(j + 1) * panelWidth_px, intensity.data());
        const size_t k = j / panelsPerShell;
        const double t0 = double(j - k * panelsPerShell) / double(panelsPerShell), halfWidth_t = 0.5 / double(panelsPerShell);
        for (int i = 0; i < rule.points(); ++i) {
            const double t = t0 + halfWidth_t * (1.0 + rule.node[size_t(i)]);  // across shell k
            const double weighted = halfWidth_t * rule.weight[size_t(i)] * intensity[size_t(i)];
            profile.mean[k] += weighted;
            profile.tilt[k] += weighted * (t - 0.5);
        }
    }
    return profile;
}

RadialProfile profileFromPoints(const std::function<double(double r_px)>& intensity, const GaussLegendre& rule,
                                const ShellLayout& layout)
{
    const auto panel = [&](double r0_px, double r1_px, double* values) {
        for (int i = 0; i < rule.points(); ++i)
            values[i] = intensity(r0_px + 0.5 * (r1_px - r0_px) * (1.0 + rule.node[size_t(i)]));
    };
    return profileFromPanels(panel, rule, layout);
}

}  // namespace focus::detail
