// The camera an image was rendered with, from its header: OpenEXR's standard attributes worldToCamera,
// worldToNDC, screenWindowWidth and pixelAspectRatio, "focus" (m) and "aperture" (f-number; OIIO calls it
// FNumber), and the renderer's focalLength (mm), focus:sensorWidth (mm) and focus:sceneUnits.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <Imath/ImathMatrix.h>
#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"

namespace focus {

/// The lens values a header may lack.
enum class LensValue { FocalLength, FilmBack, FNumber, FocusDistance };

/// "focal length (focalLength)", …: the value and the attribute that would have given it.
std::string describeLensValue(LensValue value);

/// The camera-space → NDC projection of the header (worldToCamera⁻¹ · worldToNDC, row vectors as OpenEXR
/// stores them); nullopt without both matrices or when the projection is not a perspective one.
std::optional<Imath::M44d> cameraToNDC(const OIIO::ImageSpec& spec);

/// Width of the display window on the plane one unit in front of the eye: film-back width over focal length
/// (2·tan of half the horizontal field of view). From the projection (NDC x per unit of x/z), else from
/// focalLength and focus:sensorWidth; nullopt when the header gives neither.
std::optional<double> filmWidthOverFocal(const OIIO::ImageSpec& spec);

/// Pixel width over pixel height: from the projection when the header has it (the display window's NDC scales
/// in x and y), else the PixelAspectRatio attribute, else 1.
double pixelAspectRatio(const OIIO::ImageSpec& spec);

/// `lens` ← what the header gives: focal length, film back (focus:sensorWidth, or focal length × the field of
/// view, or the field of view and film back give the focal length), f-number, focus distance, scene units.
/// Values the header lacks keep lens's own; they are returned, in the order of LensValue.
std::vector<LensValue> applyHeaderCamera(const OIIO::ImageSpec& spec, Lens& lens);

/// Writes `lens` into the header as OpenEXR's standard attributes — focalLength (mm), aperture (the f-number;
/// OIIO's FNumber), focus (m) — and focus:sensorWidth (mm), focus:sensorFit, focus:sceneUnits and focus:cocModel
/// ("fov" or "potmesil") for what they cannot hold; lensFromHeader() reads back the same lens.
void writeLensAttributes(OIIO::ImageSpec& spec, const Lens& lens);

/// The lens of the header alone (over `lens`'s CoC model and criterion): false with a one-line *error naming
/// every value the header lacks.
bool lensFromHeader(const OIIO::ImageSpec& spec, Lens& lens, std::string* error);

}  // namespace focus
