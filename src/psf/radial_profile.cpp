#include "psf/radial_profile.h"

#include <algorithm>
#include <cmath>

namespace focus::detail {
namespace {

size_t equalPartsAtMost(double length, double maxPart)
{
    return size_t(std::max(1.0, std::ceil(length / maxPart)));
}

struct Partition {
    size_t shells, panelsPerShell;
    double shell_px, panel_px;
};

Partition partition(const ShellLayout& layout)
{
    Partition p;
    p.shells = equalPartsAtMost(layout.support_px, layout.maxShell_px);
    p.shell_px = layout.support_px / double(p.shells);
    p.panelsPerShell = equalPartsAtMost(p.shell_px, layout.maxPanel_px);
    p.panel_px = p.shell_px / double(p.panelsPerShell);
    return p;
}

}  // namespace

double panelWidth_px(const ShellLayout& layout) { return partition(layout).panel_px; }

RadialProfile profileFromPanels(const PanelIntensity& panel, const GaussLegendre& rule, const ShellLayout& layout)
{
    const Partition parts = partition(layout);
    RadialProfile profile;
    profile.step_px = parts.shell_px;
    profile.mean.assign(parts.shells, 0.0);
    profile.tilt.assign(parts.shells, 0.0);
    const double halfPanel_t = 0.5 / double(parts.panelsPerShell);  // half a panel, in units of its shell
    std::vector<double> intensity(size_t(rule.points()));
    for (size_t j = 0; j < parts.shells * parts.panelsPerShell; ++j) {
        // Panel j spans [j, j + 1] · panel_px: computed from j alone, each starts where the last ended.
        panel(double(j) * parts.panel_px, double(j + 1) * parts.panel_px, intensity.data());
        const size_t k = j / parts.panelsPerShell;
        const double t0 = 2.0 * halfPanel_t * double(j % parts.panelsPerShell);
        for (int i = 0; i < rule.points(); ++i) {
            const double t = t0 + halfPanel_t * (1.0 + rule.node[size_t(i)]);  // across shell k
            const double weighted = halfPanel_t * rule.weight[size_t(i)] * intensity[size_t(i)];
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
