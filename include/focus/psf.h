// Point-spread functions: the intensity distribution inside a circle of confusion (Potmesil & Chakravarty §2.4).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "focus/lens.h"

namespace focus {

enum class PsfKind {
    Lommel,    ///< defocused diffraction pattern of a circular aperture (eqs. 14–19), physically scaled
    Airy,      ///< Airy pattern (eq. 13) stretched so its first dark ring lies on the geometric circle
    Disc,      ///< geometric optics: uniform disc
    Gaussian,  ///< sigma = CoC radius / 2
    Blades,    ///< polygonal iris
    Image,     ///< a user-supplied bokeh kernel image
};

std::optional<PsfKind> parsePsfKind(const std::string& name);
const char* psfKindName(PsfKind kind);

/// A PSF integrated over pixel areas (eq. 23) for one sample: weights of the pixels at offsets
/// [-radius, radius]² from the pixel holding the sample, row-major. After PsfBank normalises it, the weights
/// sum to 1 (eq. 24).
struct PsfTable {
    int radius = 0;
    std::vector<float> weights;

    int width() const { return 2 * radius + 1; }
    float at(int dx, int dy) const { return weights[size_t(dy + radius) * width() + size_t(dx + radius)]; }
    void resize(int r)
    {
        radius = r;
        weights.assign(size_t(width()) * width(), 0.0f);
    }
};

struct PsfParams {
    PsfKind kind = PsfKind::Disc;
    double wavelength_nm = 550.0;  ///< lommel
    int blades = 6;                ///< blades: number of iris blades (≥ 3)
    double rotation_deg = 0.0;     ///< blades, image: counter-clockwise as seen; blades: 0 puts a vertex at +x
    double roundness = 0.0;        ///< blades: 0 = straight-edged polygon, 1 = circle (radii blend linearly)
    double aspect = 1.0;           ///< width / height of the kernel: anamorphic bokeh (< 1 is taller than wide)
    std::string imagePath;         ///< image: bokeh kernel, its luminance is the intensity
};

/// The shape of a circle of confusion, as a function of the geometric CoC radius in pixels.
class Psf {
public:
    virtual ~Psf() = default;

    /// Unnormalised intensity at image-plane offset (x, y) px from the sample's image point, for a circle of
    /// confusion of radius cocRadius_px ≥ 0.
    virtual double intensity(double x_px, double y_px, double cocRadius_px) const = 0;

    /// Offsets beyond this radius carry no intensity.
    virtual double supportRadius_px(double cocRadius_px) const = 0;

    /// intensity(x, y) == intensity(−x, y) == intensity(x, −y): a centred table needs only one quadrant.
    virtual bool hasQuadrantSymmetry() const = 0;

    /// intensity(x, y) == intensity(−x, −y): the same kernel serves in front of and behind the focus plane.
    /// When false, samples in front of focus use the kernel rotated by 180°, as a real lens shows them.
    virtual bool hasPointSymmetry() const = 0;

    /// Eq. 23: `table` ← the PSF integrated over each pixel's area, for a sample at sub-pixel offset
    /// (offsetX_px, offsetY_px) ∈ [−0.5, 0.5]² from the centre of pixel (0, 0). Not normalised. The radius is
    /// chosen to cover the support. A CoC radius near zero gives a table with all weight in one pixel for
    /// the geometric kinds.
    virtual void integrateOverPixels(double cocRadius_px, double offsetX_px, double offsetY_px,
                                     PsfTable& table) const = 0;
};

/// Dimensionless diffraction scale for the Lommel PSF: v per pixel of the image plane, v = k·(d/2F)·r''
/// (eq. 17) with r'' one pixel pitch (sensorWidth / imageWidth). The defocus variable is then u = this · R_px
/// for a geometric CoC radius R_px (eq. 18; the geometric shadow edge lies at v = u).
double lommelVPerPixel(const Lens& lens, int imageWidth_px, double wavelength_nm);

/// Builds the PSF. Returns nullptr and sets *error (one line) when the parameters are unusable: aspect for
/// every kind, and those that params.kind reads (wavelength and the lens for lommel, blades and roundness for
/// blades, a readable kernel with some positive luminance for image).
std::unique_ptr<Psf> makePsf(const PsfParams& params, const Lens& lens, int imageWidth_px, std::string* error);

}  // namespace focus
