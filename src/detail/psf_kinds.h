// The constructors of the PSF kinds, for makePsf. Parameters arrive validated.
#pragma once
#include <memory>
#include <string>

#include "focus/psf.h"

namespace focus::detail {

/// vPerPixel: lommelVPerPixel of the lens and image (eqs. 17–19).
std::unique_ptr<Psf> makeLommelPsf(double vPerPixel, double aspect);
std::unique_ptr<Psf> makeAiryPsf(double aspect);
std::unique_ptr<Psf> makeDiscPsf(double aspect);
std::unique_ptr<Psf> makeGaussianPsf(double aspect);
std::unique_ptr<Psf> makeBladesPsf(int blades, double rotation_deg, double roundness, double aspect);
/// nullptr and a one-line *error naming the file when it cannot be read or has no positive luminance.
std::unique_ptr<Psf> makeImagePsf(const std::string& path, double rotation_deg, double aspect, std::string* error);

}  // namespace focus::detail
