// libFuzzer harness for focus::readImage, the reader every input of focustool goes through: OpenEXR's core
// library checks the headers and chunk leaders, then OIIO (OpenEXR's C++ library) decodes. Each input is
// written to a file named .exr, so it takes the OpenEXR path whatever its bytes.
//
// Build: cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++ -DFOCUS_FUZZ=ON && cmake --build build-asan
// Run (CI runs a fixed count of inputs, .ci/sanitize): mkdir -p /tmp/corpus && build-asan/focus_read_fuzzer
//   -max_total_time=3600 -timeout=10 /tmp/corpus samples ../shared/data/openexr-images/deep tests/data
// A crash it finds goes to tests/data/ as a regression file; tests/image_io_test.cpp reads every file there.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "focus/image_io.h"

namespace {

/// Small, so that mutations claiming large images are refused before decoding and the fuzzer keeps its pace;
/// the seeds of one small file per codec (.ci/sanitize) fit well within it.
constexpr uint64_t kMaxMemory_bytes = uint64_t(4) << 20;

const std::string& inputPath()
{
    static const std::string path = OIIO::Filesystem::temp_directory_path() + "/focus_read_fuzzer_"
                                    + std::to_string(getpid()) + ".exr";
    return path;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    // One thread: each input is small, and a report then points at the input's own work.
    OIIO::attribute("threads", 1);
    OIIO::attribute("exr_threads", 1);
    std::atexit([] { std::remove(inputPath().c_str()); });
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    FILE* file = std::fopen(inputPath().c_str(), "wb");
    if (!file)
        return 0;
    const bool written = std::fwrite(data, 1, size, file) == size;
    std::fclose(file);
    OIIO::ImageBuf image;
    std::string error;
    if (written)
        focus::readImage(inputPath(), image, &error, 0, kMaxMemory_bytes);
    return 0;
}
