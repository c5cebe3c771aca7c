// The thin lens and aperture camera of Potmesil & Chakravarty 1982, §2.2–2.3.
#pragma once
#include <optional>
#include <string>

#include "focus/units.h"

namespace focus {

/// How a depth is turned into a circle of confusion on the film.
enum class CocModel {
    /// The field of view of the pinhole render is kept while focusing, as the thin-lens cameras of Cycles, Arnold
    /// and RenderMan do: C = (F/n) · F · |1/z − 1/z_f| on a film of focal-length scale (f_px = F · width / sensor).
    FixedFieldOfView,
    /// Eq. 9 literally: the film sits at V_P, the image distance of the focus plane, which magnifies the circle
    /// by z_f / (z_f − F) relative to FixedFieldOfView.
    Potmesil,
};

/// Which side of the image the film back spans (Blender's sensor fit; Maya's film fit).
enum class SensorFit {
    Horizontal,  ///< the width (the default)
    Vertical,    ///< the height
    Auto,        ///< the larger side (Blender's default)
};

/// "horizontal", "vertical", "auto"; nullopt otherwise.
std::optional<SensorFit> parseSensorFit(const std::string& name);
const char* sensorFitName(SensorFit fit);

struct Lens {
    double focalLength_mm = 50.0;
    double fNumber = 2.8;
    double focusDistance_mm = 2000.0;   ///< object distance D of the plane in focus
    double sensorWidth_mm = 36.0;       ///< film back along the side sensorFit names; maps film mm to pixels
    SensorFit sensorFit = SensorFit::Horizontal;
    LengthUnit sceneUnits = LengthUnit::Metre;  ///< unit of depth values in images (and of `focus=` on the CLI)
    CocModel cocModel = CocModel::FixedFieldOfView;
    /// Film-plane circle that still reads as a point, for the depth-of-field limits. 0 selects the paper's
    /// criterion: a patch of diameter D/1000 at distance D (1 mil), which gives H = 1000 · F/n.
    double acceptableCoc_mm = 0.0;

    double apertureDiameter_mm() const { return focalLength_mm / fNumber; }  ///< LR = F/n
};

/// Empty when the lens is physically meaningful; otherwise a sentence saying which value is wrong.
std::string validateLens(const Lens& lens);

/// Image distance V for an object at distance D (eq. 2: 1/D + 1/V = 1/F). Infinite at D = F.
double imageDistance_mm(const Lens& lens, double objectDistance_mm);

/// Lens-to-film distance of the CoC model: V_P, the image distance of the focus plane, for CocModel::Potmesil
/// (eq. 9); F for CocModel::FixedFieldOfView (the pinhole render's scale).
double filmDistance_mm(const Lens& lens);

/// Signed diameter of the circle of confusion on the film, in mm, for a point at planar depth `depth_mm`:
/// positive behind the focus plane, negative in front of it (the sign tells a bokeh's orientation).
double signedCircleOfConfusion_mm(const Lens& lens, double depth_mm);

/// |signedCircleOfConfusion_mm| (eq. 9 for CocModel::Potmesil).
double circleOfConfusion_mm(const Lens& lens, double depth_mm);

/// Film millimetres to pixels: imageWidth_px / sensorWidth_mm.
double pixelsPerMillimetre(const Lens& lens, int imageWidth_px);

/// Circle of confusion diameter in pixels of an image `imageWidth_px` wide (signed as above).
double signedCircleOfConfusion_px(const Lens& lens, double depth_mm, int imageWidth_px);
double circleOfConfusion_px(const Lens& lens, double depth_mm, int imageWidth_px);

/// Hyperfocal distance H: (F/n)·1000 under the paper's D/1000 criterion (§2.2 observation 1), else the
/// textbook F²/(n·c) + F for the film-plane criterion c = acceptableCoc_mm.
double hyperfocalDistance_mm(const Lens& lens);

struct DepthOfField {
    double hyperfocal_mm;
    double near_mm;   ///< D⁻
    double far_mm;    ///< D⁺; +infinity when the focus is at or beyond H
    double depth_mm;  ///< D⁺ − D⁻; +infinity with far
};

/// Near and far limits of acceptable sharpness (eqs. 4–7 for the paper's criterion).
DepthOfField depthOfField(const Lens& lens);

/// `lens` for an image of `width_px` × `height_px`, its film back the width: sensorWidth_mm scaled by width / height
/// when the film spans the height (SensorFit::Vertical, or Auto on a portrait image), and sensorFit Horizontal. The
/// refocus operations resolve their lens so; every other function here takes sensorWidth_mm as the width.
Lens lensForImage(const Lens& lens, int width_px, int height_px);

/// Scene units → mm, using lens.sceneUnits.
double sceneToMillimetres(const Lens& lens, double sceneDepth);

}  // namespace focus
