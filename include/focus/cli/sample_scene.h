// A small procedural RGBA + Z scene, ray cast through a pinhole, so the README's main command and the tests
// have an input made by the project's own code. (The full stage-one renderer is a later issue.)
#pragma once
#include <cstdint>

#include <OpenImageIO/imagebuf.h>

namespace focus {

struct SampleSceneOptions {
    int width = 960;
    int height = 540;
    int supersample = 2;          ///< n×n jittered-free grid of colour samples per pixel (depth from the centre), 1–16
    double focalLength_mm = 35.0; ///< pinhole camera; with sensorWidth_mm it fixes the field of view
    double sensorWidth_mm = 36.0;
    uint64_t maxMemory_bytes = 0;  ///< what the image may take; 0 = defaultMaxMemory_bytes() (image_io.h)
};

/// dst ← channels R, G, B, A, Z (planar depth in metres along the optical axis) and id (object number) of a
/// scene of textured spheres standing on a checkered floor in front of a wall hung with small lights, 1–6 m
/// from the camera. The camera's focal length and film back are stored as the attributes "focalLength" and
/// "focus:sensorWidth". Deterministic. At most 2³⁰ colour samples (width × height × supersample²), and the
/// image within options.maxMemory_bytes, both checked before anything is allocated.
bool renderSampleScene(OIIO::ImageBuf& dst, const SampleSceneOptions& options = {}, int nthreads = 0);

}  // namespace focus
