// Integrating a PSF over pixel squares (eq. 23), shared by every PSF kind.
#pragma once
#include <functional>

#include "psf/radial_profile.h"
#include "focus/psf.h"

namespace focus::detail {

/// A geometric CoC radius below this is a point: all weight lands in the sample's own pixel. A disc of 1e-6 px
/// covers 3e-12 px², far below what float weights resolve, and treating it as a point makes a zero CoC
/// reproduce its input exactly and spares the kinds a division by a vanishing radius.
constexpr double kPointCocRadius_px = 1e-6;

/// An axis-aligned rectangle [x0, x1] × [y0, y1], in pixels relative to the sample's image point.
struct Rect {
    double x0, x1, y0, y1;
};

/// Pixel (dx, dy) of a table for a sample at (offsetX_px, offsetY_px) from the centre of pixel (0, 0).
Rect pixelRect(int dx, int dy, double offsetX_px, double offsetY_px);

/// `rect` with x divided by `aspect`: where an x-stretched kernel reads its unstretched self. The integral
/// over `rect` of the stretched kernel is `aspect` times the integral of the unstretched one over this.
Rect unstretched(const Rect& rect, double aspect);

/// Distance from the origin to the nearest and to the farthest point of `rect`.
double nearestDistance(const Rect& rect);
double farthestDistance(const Rect& rect);

/// Area of rect ∩ the disc of radius r about the origin, in closed form.
double discAreaInRect(double r, const Rect& rect);

/// The smallest table radius whose pixels hold a kernel of radius support_px about a sample at
/// (offsetX_px, offsetY_px) from the centre of pixel (0, 0).
int tableRadiusFor(double support_px, double offsetX_px, double offsetY_px);

/// Psf::intensity of a point (CoC radius below kPointCocRadius_px): 1 at the image point, 0 elsewhere.
inline double pointIntensity(double x_px, double y_px) { return x_px == 0.0 && y_px == 0.0 ? 1.0 : 0.0; }

/// table ← a single pixel of weight 1: the limit of every geometric PSF as its circle of confusion shrinks.
void makePointTable(PsfTable& table);

/// What a kernel's pixel weights may be mirrored by: none; x → −x and y → −y (about a zero offset); those and
/// x ↔ y too (about equal offsets), as a round kernel on square pixels allows.
enum class TableSymmetry { None, Quadrant, Octant };

/// table ← pixelWeight(pixelRect(dx, dy, …)) for every pixel within the support. Only the pixels the symmetry
/// does not give are evaluated (§3.2): with Quadrant and a zero offset the quadrant dx, dy ≥ 0; with Octant
/// and equal offsets also only dx ≥ dy — a round PSF's table, the costliest to integrate, in an eighth.
void fillTable(double support_px, double offsetX_px, double offsetY_px, TableSymmetry symmetry,
               const std::function<double(const Rect&)>& pixelWeight, PsfTable& table);

/// ∫∫_rect I(√(x² + y²)) dx dy for the profile I: eq. 23's h = ∫ I(r) dA_rect(r), where A_rect(r) is the exact
/// area of rect ∩ the disc of radius r (its derivative is the arc length of the circle inside the pixel).
/// Shell by shell, A_rect is the parabola through its exact values at the shell's edges and middle, which the
/// shell's mean and tilt integrate exactly: the shells' areas add up to the pixel's exact share of the support,
/// the circle's kinks (where it touches a side or a corner of the pixel) enter only one shell's small slope
/// correction, and however many rings a shell holds, its moments carry them all.
double integrateProfileOverRect(const RadialProfile& profile, const Rect& rect);

}  // namespace focus::detail
