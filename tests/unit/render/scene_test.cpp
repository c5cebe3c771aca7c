#include "focus/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "test_support.h"

namespace {

using focus::test::scratchDir;
using focus::test::lineCount;

std::string samplePath(const std::string& name) { return std::string(FOCUS_SOURCE_DIR) + "/samples/" + name; }

/// Writes `json` to a file in a fresh scratch folder and returns its path.
std::string writeSceneFile(const std::string& json)
{
    const std::string path = scratchDir() + "/scene.json";
    std::ofstream(path) << json;
    return path;
}

const char* kCamera = R"("camera": {"position": [0, 0, 0], "lookAt": [0, 0, 1], "focalLength_mm": 50,
                                     "sensorWidth_mm": 36, "width": 64, "height": 48})";

std::string sceneWith(const std::string& shapes, const std::string& camera = kCamera)
{
    return "{" + camera + R"(, "materials": {"grey": {"albedo": 0.5}}, "shapes": [)" + shapes + "]}";
}

/// Loads `json` expecting failure; returns the error after checking it is one line naming the file.
std::string loadError(const std::string& json)
{
    const std::string path = writeSceneFile(json);
    focus::Scene scene;
    std::string error;
    EXPECT_FALSE(focus::loadScene(path, scene, &error));
    EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << error;
    EXPECT_EQ(lineCount(error), 0) << error;
    return error;
}

const focus::SceneShape& shapeNamed(const focus::Scene& scene, const std::string& name)
{
    auto it = std::find_if(scene.shapes.begin(), scene.shapes.end(),
                           [&](const focus::SceneShape& s) { return s.name == name; });
    EXPECT_NE(it, scene.shapes.end()) << name;
    return *it;
}

TEST(Scene, PotmesilSampleIsThePapersTestScene)
{
    // §4: a 100 mm cube at ~550 mm, a 20 mm-radius sphere at ~290 mm, a background sphere at ~980 mm enclosing
    // the camera and the light; 55 mm lens, 30 × 30 mm image area.
    focus::Scene scene;
    std::string error;
    ASSERT_TRUE(focus::loadScene(samplePath("potmesil.json"), scene, &error)) << error;
    EXPECT_EQ(scene.units, focus::LengthUnit::Millimetre);
    EXPECT_EQ(scene.camera.focalLength_mm, 55.0);
    EXPECT_EQ(scene.camera.sensorWidth_mm, 30.0);
    EXPECT_EQ(scene.camera.width, scene.camera.height);  // square film and image
    const focus::SceneShape& cube = shapeNamed(scene, "cube");
    EXPECT_EQ(cube.kind, focus::SceneShape::Kind::Box);
    EXPECT_EQ(cube.halfSize, Imath::V3d(50.0));
    EXPECT_NEAR(cube.centre.z, 550.0, 15.0);
    const focus::SceneShape& sphere = shapeNamed(scene, "sphere");
    EXPECT_EQ(sphere.radius, 20.0);
    EXPECT_NEAR(sphere.centre.length(), 290.0, 10.0);
    const focus::SceneShape& background = shapeNamed(scene, "background");
    EXPECT_NEAR(background.centre.z + background.radius, 980.0, 1e-9);  // where the optical axis meets it
    EXPECT_LT((scene.camera.position - background.centre).length(), background.radius);
    ASSERT_EQ(scene.lights.size(), 1u);
    EXPECT_LT((scene.lights[0].position - background.centre).length(), background.radius);
}

TEST(Scene, EverySampleLoads)
{
    for (const char* name : {"potmesil.json", "edges.json", "bokeh.json"}) {
        focus::Scene scene;
        std::string error;
        EXPECT_TRUE(focus::loadScene(samplePath(name), scene, &error)) << error;
        EXPECT_FALSE(scene.shapes.empty()) << name;
    }
}

TEST(Scene, EdgesHasASemiTransparentPaneAndBokehHasBrightEmitters)
{
    focus::Scene edges, bokeh;
    std::string error;
    ASSERT_TRUE(focus::loadScene(samplePath("edges.json"), edges, &error)) << error;
    ASSERT_TRUE(focus::loadScene(samplePath("bokeh.json"), bokeh, &error)) << error;
    EXPECT_LT(edges.materials[size_t(shapeNamed(edges, "pane").material)].alpha, 1.0f);
    int emitters = 0;
    for (const focus::SceneShape& s : bokeh.shapes)
        emitters += bokeh.materials[size_t(s.material)].emission.x > 10.0f ? 1 : 0;
    EXPECT_GE(emitters, 5);
}

TEST(Scene, MissingFileIsNamed)
{
    focus::Scene scene;
    std::string error;
    EXPECT_FALSE(focus::loadScene("/nonexistent/scene.json", scene, &error));
    EXPECT_EQ(error, "/nonexistent/scene.json: no such file");
}

TEST(Scene, BadJsonGivesLineAndColumn)
{
    const std::string error = loadError("{\n  \"units\": \"m\",\n  \"camera\": {]\n}");
    EXPECT_NE(error.find("bad JSON"), std::string::npos) << error;
    EXPECT_NE(error.find("line 3"), std::string::npos) << error;
}

TEST(Scene, UnknownShapeTypeIsNamed)
{
    const std::string error = loadError(sceneWith(R"({"type": "sphere", "centre": [0, 0, 5], "radius": 1,
                                                      "material": "grey"},
                                                     {"type": "torus", "material": "grey"})"));
    EXPECT_NE(error.find("shapes[1].type"), std::string::npos) << error;
    EXPECT_NE(error.find("torus"), std::string::npos) << error;
}

TEST(Scene, MissingCameraFieldIsNamed)
{
    const std::string error = loadError(sceneWith(
        "", R"("camera": {"position": [0, 0, 0], "lookAt": [0, 0, 1], "sensorWidth_mm": 36, "width": 8, "height": 8})"));
    EXPECT_NE(error.find("camera.focalLength_mm is missing"), std::string::npos) << error;
}

TEST(Scene, MisspeltFieldAndUnknownMaterialAreRejected)
{
    std::string error = loadError(sceneWith(R"({"type": "sphere", "centre": [0, 0, 5], "raduis": 1, "material": "grey"})"));
    EXPECT_NE(error.find("shapes[0].raduis is not a field here"), std::string::npos) << error;
    error = loadError(sceneWith(R"({"type": "sphere", "centre": [0, 0, 5], "radius": 1, "material": "gray"})"));
    EXPECT_NE(error.find("shapes[0].material"), std::string::npos) << error;
    EXPECT_NE(error.find("gray"), std::string::npos) << error;
    error = loadError(sceneWith(R"({"type": "sphere", "centre": [0, 0], "radius": 1, "material": "grey"})"));
    EXPECT_NE(error.find("shapes[0].centre must be an array of 3 numbers"), std::string::npos) << error;
}

TEST(Scene, WorldToCameraLooksAlongPlusZWithXRight)
{
    focus::SceneCamera camera;
    camera.position = {1, 2, 3};
    camera.lookAt = {1, 2, 10};
    const Imath::M44d m = focus::worldToCamera(camera);
    Imath::V3d p;
    m.multVecMatrix(Imath::V3d(2, 2, 5), p);  // right of and in front of the camera
    EXPECT_NEAR((p - Imath::V3d(1, 0, 2)).length(), 0.0, 1e-12);

    camera.lookAt = {1, 2, -10};  // turned round: world −x is now on the right
    focus::worldToCamera(camera).multVecMatrix(Imath::V3d(0, 2, 1), p);
    EXPECT_NEAR((p - Imath::V3d(1, 0, 2)).length(), 0.0, 1e-12);
}

TEST(Scene, WorldToNDCSpansTheDisplayWindow)
{
    focus::SceneCamera camera;
    camera.position = {0.5, -1, 2};
    camera.lookAt = {3, 0, 7};
    camera.focalLength_mm = 35;
    camera.sensorWidth_mm = 24;
    const Imath::M44d toCamera = focus::worldToCamera(camera), toNDC = focus::worldToNDC(camera, 300, 200);
    const Imath::M44d cameraToWorld = toCamera.inverse();
    // The camera-space point at depth 4 on the ray through the upper-right corner of the film.
    const double halfWidth = 12.0 / 35.0, halfHeight = halfWidth * 200.0 / 300.0;
    Imath::V3d world, ndc;
    cameraToWorld.multVecMatrix(Imath::V3d(halfWidth * 4, halfHeight * 4, 4), world);
    toNDC.multVecMatrix(world, ndc);
    EXPECT_NEAR(ndc.x, 1.0, 1e-9);
    EXPECT_NEAR(ndc.y, 0.0, 1e-9);
    toNDC.multVecMatrix(camera.lookAt, ndc);
    EXPECT_NEAR(ndc.x, 0.5, 1e-9);
    EXPECT_NEAR(ndc.y, 0.5, 1e-9);
}

}  // namespace
