// Memory and time bounded for every input and every modifier: damaged and oversized VDB files, deep samples
// past --maxmem, sizes and work past what a frame may take, inputs that are not files. Each is one line and
// status 1, well within the time limit, never a signal.
#include "test_support.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <sys/resource.h>
#include <sys/stat.h>

using focus::test::fileBytes;
using focus::test::lineCount;
using focus::test::readBack;
using focus::test::runFocustool;
using focus::test::sample;
using focus::test::scratchDir;

namespace {

/// Every run here is refused at once, or finishes in seconds; a hang or a crawl through gigabytes fails.
constexpr int kTimeLimit_s = 30;
const std::string kFogCamera = "--camera:focal=50:sensor=36:res=32x32:eye=-40,30,300:target=-40,30,470";
const std::string kLens = "--lens:focal=50:fstop=2:focus=0.5";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// Runs `args`, which must fail with one line holding `expected`, within the time limit.
void expectRefused(const std::vector<std::string>& args, const std::string& expected)
{
    const auto r = runFocustool(args, {}, kTimeLimit_s);
    SCOPED_TRACE(args.back());
    ASSERT_FALSE(r.timedOut);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_TRUE(contains(r.err, expected)) << r.err;
}

/// samples/puff.vdb with the 4-byte little-endian `value` written over the 4 bytes `offset` past the first
/// occurrence of `marker`.
std::string patchedPuff(const std::string& dir, const std::string& marker, size_t offset, uint32_t value)
{
    std::string bytes = fileBytes(sample("puff.vdb"));
    const size_t at = bytes.find(marker);
    EXPECT_NE(at, std::string::npos) << marker;
    std::memcpy(&bytes[at + offset], &value, sizeof(value));
    const std::string path = dir + "/patched.vdb";
    focus::test::writeFileBytes(path, bytes);
    return path;
}

TEST(HostileBounds, ADamagedVdbIsRefusedBeforeOpenVdbReadsIt)
{
    // Flipped bytes that OpenVDB 10 trusts: a delayed-load record claiming 4 billion leaves (4 GB and 32 GB
    // allocated), a grid's metadata name claiming 2 GB, a metadata value claiming 4 GB.
    const std::string dir = scratchDir();
    const struct {
        std::string marker;
        size_t offset;
        uint32_t value;
    } damages[] = {{"__delayedload", 17, 0xffffffffu}, {"class", size_t(-4), 0x7fffffffu}, {"string", 6, 0xfffffff0u}};
    for (const auto& damage : damages) {
        SCOPED_TRACE(damage.marker);
        const std::string path = patchedPuff(dir, damage.marker, damage.offset, damage.value);
        expectRefused({kFogCamera, "--vdbdeep:file=" + path}, path + ": is damaged");
        expectRefused({path, kFogCamera, "--vdbdeep"}, path + ": is damaged");
    }
}

TEST(HostileBounds, VdbInputsThatAreNotFilesAreRefused)
{
    const std::string dir = scratchDir(), fifo = dir + "/fog.vdb";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    expectRefused({kFogCamera, "--vdbdeep:file=" + fifo}, fifo + ": is not a regular file");
    expectRefused({kFogCamera, "--vdbdeep:file=" + dir}, dir + ": is a folder");
    expectRefused({"--maxmem", "300K", kFogCamera, "--vdbdeep:file=" + sample("puff.vdb")}, "--maxmem");
}

TEST(HostileBounds, DeepFogSamplesAreBoundedByMaxmem)
{
    // A sample's alpha at most 1e-9 would cut one pixel of opaque fog into 2.8e10 samples: refused before the
    // march. Within the alpha's bound but past --maxmem, the march stops and fails.
    expectRefused({kFogCamera, "--vdbdeep:file=" + sample("puff.vdb") + ":maxalpha=1e-9"}, "(maxalpha)");
    expectRefused({"--maxmem", "1M", "--camera:focal=50:sensor=36:res=64x64:eye=-40,30,300:target=-40,30,470",
                   "--vdbdeep:file=" + sample("puff.vdb")},
                  "deep samples of the 64x64 pixels need more than the memory limit of 1.0 MB (--maxmem)");
    expectRefused({kFogCamera, "--vdbdeep:file=" + sample("puff.vdb") + ":step=0.01"}, "finer than 1/16 of the voxel");
}

TEST(HostileBounds, SizesPastTheMemoryLimitAreRefusedBeforeAllocating)
{
    // Each of these once died by a signal: a pixel written into an image that could not be allocated (SIGFPE),
    // an assertion in OIIO's text rendering (SIGABRT).
    expectRefused({"--scene", sample("potmesil.json"), "--render:width=65536:height=65536"},
                  "a 65536x65536 image needs about");
    expectRefused({"--scene", sample("potmesil.json"), "--render:mode=deep:width=65536:height=65536"}, "--maxmem");
    expectRefused({"--scene", sample("potmesil.json"), "--render:width=100000:height=100000"},
                  "width=100000 must be in [1, 65536]");
    expectRefused({"--maxmem", "1G", "--samplescene:width=10000:height=10000:supersample=1"},
                  "a 10000x10000 image needs about 2.2 GB, more than the memory limit of 1.0 GB (--maxmem)");
    expectRefused({"--psfplot:width=20000:height=20000"}, "larger than 16384 pixels a side");
    expectRefused({"--maxmem", "64M", "--psfplot:width=16000:height=16000"}, "--maxmem");
    std::string u35 = "0";
    for (int i = 1; i < 35; ++i)
        u35 += "," + std::to_string(i);
    expectRefused({"--psfplot:u=" + u35}, "a plot holds 1 to 32 curves");
    expectRefused({"--scene", sample("potmesil.json"), "--render:width=-1:height=32"}, "width=-1 must be in [1, 65536]");
}

TEST(HostileBounds, ALegendTallerThanItsPlotIsCut)
{
    std::string u20 = "0";
    for (int i = 1; i < 20; ++i)
        u20 += "," + std::to_string(i);
    const std::string dir = scratchDir();
    const auto r = runFocustool({"--psfplot:u=" + u20 + ":height=120", "-o", dir + "/plot.png"}, {}, kTimeLimit_s);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(readBack(dir + "/plot.png").spec().height, 120);
}

TEST(HostileBounds, ModifierRangesAndWorkAreCheckedUpFront)
{
    // Each of these ran past 30 s.
    expectRefused({"--psfplot:vmax=1e6"}, "vmax=1000000 must lie in (0, 1000]");
    expectRefused({"--samplescene:width=48:height=32", kLens, "--defocus:psf=lommel:wavelength=1e-3"},
                  "wavelength=0.001 nm lies outside 100–20000 nm");
    expectRefused({"--samplescene:width=48:height=32", kLens, "--defocus:psf=lommel:wavelengths=610,550,1e-3"},
                  "wavelength=0.001 nm lies outside");
    expectRefused({"--samplescene:width=48:height=32", kLens, "--refocus:spp=1e9"}, "spp=1e9 must be in [1, 1048576]");
    expectRefused({"--samplescene:width=2000:height=1000:supersample=1", kLens, "--refocus:spp=65536"},
                  "lens rays, more than the 1e+10 a frame may take");
    expectRefused({"--samplescene:width=48:height=32", kLens, "--refocus:adaptive=1:nl=1e7"}, "N_l (nl) must lie in");
    expectRefused({"--samplescene:supersample=1000"}, "supersample=1000 must be in [1, 16]");
    expectRefused({"--samplescene:width=20000:height=20000:supersample=4"}, "colour samples, more than");
}

TEST(HostileMessages, ScenesThatAreNotFilesSayWhatTheyAre)
{
    const std::string dir = scratchDir(), fifo = dir + "/scene.json";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    expectRefused({"--scene", dir}, dir + ": is a folder, not a scene file");
    expectRefused({"--scene", fifo}, fifo + ": is not a regular file");
    expectRefused({"--scene", "/dev/zero"}, "/dev/zero: is not a regular file");
    expectRefused({"--scene", dir + "/none.json"}, "none.json: no such file");
}

TEST(HostileMessages, CameraErrorsAreTheCamerasNotTheLenss)
{
    const auto r = runFocustool({"--camera:focal=50:fstop=0:focus=2"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(r.err.rfind("focustool: --camera: ", 0), 0u) << r.err;
    EXPECT_FALSE(contains(r.err, "--lens")) << r.err;
}

#if defined(__SANITIZE_ADDRESS__)
#define FOCUS_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FOCUS_ADDRESS_SANITIZER 1
#endif
#endif

TEST(HostileMessages, AMachineOutOfMemoryIsNotBlamedOnMaxmem)
{
#ifdef FOCUS_ADDRESS_SANITIZER
    GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: an address-space limit stops it";
#else
    // --maxmem allows the 3.5 GB image; an address-space limit of 3 GB, as a busy machine, does not.
    rlimit previous{};
    getrlimit(RLIMIT_AS, &previous);
    rlimit tight = previous;
    tight.rlim_cur = rlim_t(3) << 30;
    ASSERT_EQ(setrlimit(RLIMIT_AS, &tight), 0);
    const auto r = runFocustool({"--maxmem", "100G", "--samplescene:width=12000:height=12000:supersample=1"}, {},
                                kTimeLimit_s);
    setrlimit(RLIMIT_AS, &previous);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_TRUE(contains(r.err, "out of memory")) << r.err;
    EXPECT_FALSE(contains(r.err, "--maxmem")) << r.err;
#endif
}

}  // namespace
