// The camera from an image's header: the renderer's images, OpenEXR's standard attributes, missing values.
#include "focus/camera.h"
#include "focus/cli/command.h"

#include <gtest/gtest.h>

#include <cmath>

#include "focus/render.h"
#include "focus/scene.h"

namespace {

focus::Scene potmesilScene()
{
    focus::Scene scene;
    std::string why;
    EXPECT_TRUE(focus::loadScene(std::string(FOCUS_SOURCE_DIR) + "/samples/potmesil.json", scene, &why)) << why;
    return scene;
}

TEST(Camera, FieldOfViewAndPixelAspectFromTheProjection)
{
    // The renderer writes worldToCamera and worldToNDC: the 55 mm lens on 30 mm film, square pixels.
    focus::Scene scene = potmesilScene();
    scene.camera.position = {10, -20, 30};  // a camera away from the origin: the projection is what matters
    focus::PinholeOptions options;
    options.width = 32;
    options.height = 24;
    OIIO::ImageBuf image;
    ASSERT_TRUE(focus::renderPinhole(image, scene, options)) << image.geterror();
    ASSERT_TRUE(focus::cameraToNDC(image.spec()));
    EXPECT_NEAR(*focus::filmWidthOverFocal(image.spec()), 30.0 / 55.0, 1e-6);
    EXPECT_NEAR(focus::pixelAspectRatio(image.spec()), 1.0, 1e-6);
}

TEST(Camera, AttributesWithoutMatrices)
{
    OIIO::ImageSpec spec(200, 100, 4, OIIO::TypeFloat);
    EXPECT_FALSE(focus::filmWidthOverFocal(spec));
    EXPECT_EQ(focus::pixelAspectRatio(spec), 1.0);
    spec.attribute("focalLength", 40.0f);
    spec.attribute("focus:sensorWidth", 24.0f);
    spec.attribute("PixelAspectRatio", 2.0f);
    EXPECT_NEAR(*focus::filmWidthOverFocal(spec), 0.6, 1e-6);
    EXPECT_EQ(focus::pixelAspectRatio(spec), 2.0);
}

TEST(Camera, TheLensOfAThinLensRender)
{
    // A thin-lens render records its f-number and focus too: the header alone is a lens.
    const focus::Scene scene = potmesilScene();
    focus::Lens lens;
    lens.focalLength_mm = 55.0;
    lens.sensorWidth_mm = 30.0;
    lens.sceneUnits = focus::LengthUnit::Millimetre;
    lens.fNumber = 11.0;
    lens.focusDistance_mm = 550.0;
    focus::ThinLensOptions options;
    options.width = options.height = 8;
    options.samplesPerPixel = 1;
    OIIO::ImageBuf image;
    ASSERT_TRUE(focus::renderThinLens(image, scene, lens, options)) << image.geterror();
    focus::Lens fromHeader;
    std::string why;
    ASSERT_TRUE(focus::lensFromHeader(image.spec(), fromHeader, &why)) << why;
    EXPECT_NEAR(fromHeader.focalLength_mm, 55.0, 1e-5);
    EXPECT_NEAR(fromHeader.sensorWidth_mm, 30.0, 1e-5);
    EXPECT_NEAR(fromHeader.fNumber, 11.0, 1e-5);
    EXPECT_NEAR(fromHeader.focusDistance_mm, 550.0, 1e-3);
    EXPECT_EQ(fromHeader.sceneUnits, focus::LengthUnit::Millimetre);
}

TEST(Camera, MissingValuesAreNamed)
{
    // A pinhole render has no aperture and no focus; a bare header has nothing.
    focus::PinholeOptions options;
    options.width = options.height = 8;
    OIIO::ImageBuf pinhole;
    ASSERT_TRUE(focus::renderPinhole(pinhole, potmesilScene(), options));
    focus::Lens lens;
    EXPECT_EQ(focus::applyHeaderCamera(pinhole.spec(), lens),
              (std::vector<focus::LensValue>{focus::LensValue::FNumber, focus::LensValue::FocusDistance}));
    EXPECT_NEAR(lens.focalLength_mm, 55.0, 1e-5);
    std::string why;
    EXPECT_FALSE(focus::lensFromHeader(OIIO::ImageSpec(4, 4, 3, OIIO::TypeFloat), lens, &why));
    for (const char* named :
         {"focal length (focalLength)", "film back", "f-number (aperture)", "focus distance (focus)"})
        EXPECT_NE(why.find(named), std::string::npos) << why;
    EXPECT_STREQ(focus::lensModifierFor(focus::LensValue::FNumber), "fstop");
}

TEST(Camera, FocalLengthFromFilmBackAndFieldOfView)
{
    OIIO::ImageSpec spec(64, 64, 4, OIIO::TypeFloat);
    spec.attribute("focus:sensorWidth", 36.0f);
    const Imath::M44f worldToCamera;  // identity
    // x_ndc = 2·x/z + 0.5: the display window spans z/2 across at depth z, a film back half the focal length.
    const Imath::M44f worldToNDC(2, 0, 0, 0, 0, -2, 0, 0, 0.5f, 0.5f, 0, 1, 0, 0, 1, 0);
    spec.attribute("worldToCamera", OIIO::TypeMatrix44, &worldToCamera);
    spec.attribute("worldToNDC", OIIO::TypeMatrix44, &worldToNDC);
    focus::Lens lens;
    const auto missing = focus::applyHeaderCamera(spec, lens);
    EXPECT_NEAR(lens.focalLength_mm, 72.0, 1e-5);
    EXPECT_NEAR(lens.sensorWidth_mm, 36.0, 1e-5);
    EXPECT_EQ(missing.size(), 2u);
}

}  // namespace
