// focustool against what a render farm throws at it: NaN and infinite values, unusable depth, absurd lenses,
// files claiming sizes they do not hold, outputs that cannot be written, and the same job on 1 and 2 threads.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/strutil.h>

#include <OpenEXR/openexr.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using focus::test::makeImage;
using focus::test::runFocustool;
using focus::test::scratchDir;
using focus::test::writeExr;
using focus::test::fileBytes;
using focus::test::folderEntries;
using focus::test::readBack;
using focus::test::writeFileBytes;

namespace {

const std::string kLens = "--lens:focal=50:fstop=2:focus=0.5";
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

/// A grey RGBA image at depth 4: out of focus for kLens, a CoC of about two pixels.
OIIO::ImageBuf greyScene(int width = 48, int height = 32)
{
    OIIO::ImageBuf buf = makeImage(width, height, {"R", "G", "B", "A", "Z"});
    const float pixel[] = {0.5f, 0.5f, 0.5f, 1.0f, 4.0f};
    OIIO::ImageBufAlgo::fill(buf, pixel);
    return buf;
}

void setPixel(OIIO::ImageBuf& buf, int x, int y, int channel, float value)
{
    std::vector<float> pixel(size_t(buf.nchannels()));
    buf.getpixel(x, y, pixel.data());
    pixel[size_t(channel)] = value;
    buf.setpixel(x, y, pixel.data());
}

bool allFinite(const OIIO::ImageBuf& buf)
{
    const auto stats = OIIO::ImageBufAlgo::computePixelStats(buf);
    return std::all_of(stats.nancount.begin(), stats.nancount.end(), [](auto n) { return n == 0; })
           && std::all_of(stats.infcount.begin(), stats.infcount.end(), [](auto n) { return n == 0; });
}

int lines(const std::string& text) { return int(std::count(text.begin(), text.end(), '\n')); }

/// Refocuses the grey scene with a NaN red at (10, 10) and an infinite green at (30, 20) by `defocus`.
focus::test::RunResult defocusNonFiniteColour(const std::string& dir, const std::string& defocus)
{
    OIIO::ImageBuf scene = greyScene();
    setPixel(scene, 10, 10, 0, kNaN);
    setPixel(scene, 30, 20, 1, kInf);
    writeExr(scene, dir + "/in.exr");
    return runFocustool({dir + "/in.exr", kLens, defocus, "-o:type=float", dir + "/out.exr"});
}

TEST(HostileValues, NaNAndInfiniteColourIsDroppedAndCountedInOneWarning)
{
    const std::string dir = scratchDir();
    const auto r = defocusNonFiniteColour(dir, "--defocus");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("warning: --defocus: dropped 2 samples with NaN or infinite colour"), std::string::npos)
        << r.err;
    EXPECT_TRUE(allFinite(OIIO::ImageBufAlgo::channels(readBack(dir + "/out.exr"), 4, {0, 1, 2, 3})));
}

TEST(HostileValues, NonFiniteColourIsClampedOnRequest)
{
    const std::string dir = scratchDir();
    const auto r = defocusNonFiniteColour(dir, "--defocus:nonfinite=clamp");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("clamped 2 samples with NaN or infinite colour"), std::string::npos) << r.err;
    const OIIO::ImageBuf out = readBack(dir + "/out.exr");
    EXPECT_TRUE(allFinite(OIIO::ImageBufAlgo::channels(out, 4, {0, 1, 2, 3})));
    // Clamped to the image's own range, the grey field stays grey around the fixed samples.
    EXPECT_NEAR(out.getchannel(30, 20, 0, 1), 0.5f, 1e-4f);
    EXPECT_NEAR(out.getchannel(10, 10, 0, 1), 0.5f, 1e-4f);
}

TEST(HostileValues, RefocusContainsNonFiniteColourAsDefocusDoes)
{
    // Four spoilt samples, flat and deep: each would be in every ray that crosses it, and in every pixel near it
    // through the frequency maps of adaptive=1.
    const std::string dir = scratchDir();
    OIIO::ImageBuf flat = greyScene();
    for (int which = 0; which < 4; ++which)
        setPixel(flat, 10 + 8 * which, 10 + 4 * which, which % 2, which < 2 ? kNaN : kInf);
    writeExr(flat, dir + "/flat.exr");
    const OIIO::ImageBuf deep = OIIO::ImageBufAlgo::deepen(flat);
    ASSERT_TRUE(deep.write(dir + "/deep.exr", OIIO::TypeFloat)) << deep.geterror();
    for (const char* input : {"flat.exr", "deep.exr"})
        for (const std::string policy : {"drop", "clamp"})
            for (const char* refocus : {"--refocus:spp=16", "--refocus:adaptive=1:quality=100"}) {
                SCOPED_TRACE(std::string(input) + " " + refocus + " " + policy);
                const auto r = runFocustool({dir + "/" + input, kLens, refocus + (":nonfinite=" + policy),
                                             "-o:type=float", dir + "/out.exr"});
                ASSERT_EQ(r.exitCode, 0) << r.err;
                EXPECT_EQ(lines(r.err), 1) << r.err;
                const std::string done = policy == "drop" ? "dropped" : "clamped";
                EXPECT_NE(r.err.find("warning: --refocus: " + done + " 4 samples with NaN or infinite colour"),
                          std::string::npos)
                    << r.err;
                EXPECT_TRUE(allFinite(readBack(dir + "/out.exr")));
            }
    const auto r = runFocustool({dir + "/flat.exr", kLens, "--refocus:nonfinite=keep"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("nonfinite=keep is not drop or clamp"), std::string::npos) << r.err;
}

TEST(HostileValues, UnusableDepthIsSkippedAndCountedAndFarDepthStaysFinite)
{
    const std::string dir = scratchDir();
    OIIO::ImageBuf scene = greyScene();
    setPixel(scene, 5, 5, 4, kNaN);
    setPixel(scene, 6, 5, 4, 0.0f);
    setPixel(scene, 7, 5, 4, -1.0f);
    setPixel(scene, 8, 5, 4, 1e30f);  // far beyond any far plane: the CoC of a point at infinity
    writeExr(scene, dir + "/in.exr");
    const auto r = runFocustool({dir + "/in.exr", kLens, "--defocus", "-o:type=float", dir + "/out.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("skipped 3 samples whose depth is not a positive number"), std::string::npos) << r.err;
    EXPECT_TRUE(allFinite(OIIO::ImageBufAlgo::channels(readBack(dir + "/out.exr"), 4, {0, 1, 2, 3})));
}

TEST(HostileValues, AbsurdLensesAreOneLineErrors)
{
    for (const char* lens : {"--lens:focal=50:fstop=0:focus=2", "--lens:focal=50:fstop=2:focus=0.01",
                             "--lens:focal=-5:fstop=2:focus=2", "--lens:focal=50:fstop=nan:focus=2"}) {
        SCOPED_TRACE(lens);
        const auto r = runFocustool({"--samplescene:width=16:height=16", lens, "--defocus"});
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_EQ(lines(r.err), 1) << r.err;
    }
}

/// A real 4×4 EXR whose header is patched to claim a data and display window of 100000 × 100000.
std::string claimHugeWindow(const std::string& dir)
{
    OIIO::ImageBuf small = makeImage(4, 4, {"R", "G", "B", "A"});
    small.specmod().attribute("compression", "none");
    writeExr(small, dir + "/small.exr");
    std::string bytes = fileBytes(dir + "/small.exr");
    for (const char* attribute : {"dataWindow", "displayWindow"}) {
        const std::string key = std::string(attribute) + '\0' + "box2i" + '\0';
        const size_t at = bytes.find(key);
        EXPECT_NE(at, std::string::npos) << attribute;
        const int32_t box[4] = {0, 0, 99999, 99999};
        bytes.replace(at + key.size() + 4, sizeof(box), reinterpret_cast<const char*>(box), sizeof(box));
    }
    return bytes;
}

TEST(HostileSizes, AHundredThousandSquareImageIsRefusedBeforeAllocation)
{
    const std::string dir = scratchDir();
    writeFileBytes(dir + "/huge.exr", claimHugeWindow(dir));
    const auto r = runFocustool({dir + "/huge.exr", "-o", dir + "/out.exr"}, {}, 10);
    ASSERT_FALSE(r.timedOut);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("100000 x 100000"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("--maxmem"), std::string::npos) << r.err;
    EXPECT_FALSE(OIIO::Filesystem::exists(dir + "/out.exr"));
}

TEST(HostileSizes, MaxmemBoundsWhatAnInputMayTake)
{
    const std::string dir = scratchDir();
    writeExr(greyScene(), dir + "/in.exr");
    auto r = runFocustool({"--maxmem", "1K", dir + "/in.exr", "-o", dir + "/out.exr"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("memory limit of 1 KB"), std::string::npos) << r.err;
    r = runFocustool({"--maxmem", "64M", dir + "/in.exr", "-o", dir + "/out.exr"});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    r = runFocustool({"--maxmem", "lots", dir + "/in.exr"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("--maxmem lots is not a size"), std::string::npos) << r.err;
}

/// A 16×16 deep image of `samplesPerPixel` samples per pixel (R, G, B, A, Z), ZIPS compressed.
void writeDeep(const std::string& path, int samplesPerPixel)
{
    OIIO::ImageSpec spec(16, 16, 5, OIIO::TypeFloat);
    spec.channelnames = {"R", "G", "B", "A", "Z"};
    spec.deep = true;
    spec.attribute("compression", "zips");
    OIIO::ImageBuf deep(spec);
    OIIO::DeepData& data = *deep.deepdata();
    for (int64_t p = 0; p < data.pixels(); ++p) {
        data.set_samples(p, samplesPerPixel);
        for (int s = 0; s < samplesPerPixel; ++s)
            for (int c = 0; c < 5; ++c)
                data.set_deep_value(p, c, s, c == 4 ? 1.0f + s : 0.25f);
    }
    ASSERT_TRUE(deep.write(path)) << deep.geterror();
}

TEST(HostileSizes, DeepSamplesCountAgainstMaxmem)
{
    const std::string dir = scratchDir();
    writeDeep(dir + "/deep.exr", 64);  // 16384 samples of 20 bytes
    const auto r = runFocustool({"--maxmem", "256K", dir + "/deep.exr", "-o", dir + "/out.exr"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("memory limit"), std::string::npos) << r.err;
}

TEST(HostileSizes, ADeepChunkClaimingATerabyteOfSamplesIsRefused)
{
    const std::string dir = scratchDir();
    writeDeep(dir + "/deep.exr", 2);
    // Chunk 0's leader: y, packed sample-count table size, packed size, unpacked size, then the table.
    exr_context_t exr = nullptr;
    ASSERT_EQ(exr_start_read(&exr, (dir + "/deep.exr").c_str(), nullptr), EXR_ERR_SUCCESS);
    exr_chunk_info_t chunk{};
    ASSERT_EQ(exr_read_scanline_chunk_info(exr, 0, 0, &chunk), EXR_ERR_SUCCESS);
    exr_finish(&exr);
    std::string bytes = fileBytes(dir + "/deep.exr");
    const uint64_t terabyte = uint64_t(1) << 40;
    bytes.replace(chunk.sample_count_data_offset - 8, 8, reinterpret_cast<const char*>(&terabyte), 8);
    writeFileBytes(dir + "/claim.exr", bytes);
    const auto r = runFocustool({dir + "/claim.exr", "-o", dir + "/out.exr"}, {}, 10);
    ASSERT_FALSE(r.timedOut);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("damaged OpenEXR file"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("1099511627776"), std::string::npos) << r.err;
}

TEST(HostileFiles, TruncatedFilesFoldersAndDevicesAreOneLineErrors)
{
    const std::string dir = scratchDir();
    writeExr(greyScene(), dir + "/in.exr");
    const std::string whole = fileBytes(dir + "/in.exr");
    writeFileBytes(dir + "/cut.exr", whole.substr(0, whole.size() / 2));
    writeFileBytes(dir + "/text.exr", "not an image\n");
    for (const std::string& input : {dir + "/cut.exr", dir + "/text.exr", dir, std::string("/dev/zero")}) {
        SCOPED_TRACE(input);
        const auto r = runFocustool({input, "-o", dir + "/out.exr"}, {}, 10);
        ASSERT_FALSE(r.timedOut);
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_EQ(lines(r.err), 1) << r.err;
        EXPECT_NE(r.err.find(input), std::string::npos) << r.err;
    }
    EXPECT_EQ(folderEntries(dir), (std::vector<std::string>{"cut.exr", "in.exr", "text.exr"}));
}

TEST(HostileOutputs, AnOutputMayReplaceItsInput)
{
    const std::string dir = scratchDir();
    writeExr(greyScene(), dir + "/frame.exr");
    const std::string before = fileBytes(dir + "/frame.exr");
    const auto r = runFocustool({dir + "/frame.exr", kLens, "--defocus", "-o", dir + "/frame.exr"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(fileBytes(dir + "/frame.exr"), before);
    const OIIO::ImageBuf after = readBack(dir + "/frame.exr");
    EXPECT_EQ(after.spec().width, 48);
    EXPECT_NEAR(after.getchannel(24, 16, 0, 0), 0.5f, 1e-3f);
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"frame.exr"});
}

TEST(HostileOutputs, UnwritablePlacesFailWithNothingLeftBehind)
{
    const std::string dir = scratchDir();
    OIIO::Filesystem::create_directory(dir + "/folder");
    for (const std::string& output : {dir + "/missing/out.exr", dir + "/folder", std::string("/proc/focus_out.exr"),
                                      dir + "/out.unknownformat"}) {
        SCOPED_TRACE(output);
        const auto r = runFocustool({"--samplescene:width=16:height=16", "-o", output});
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_EQ(lines(r.err), 1) << r.err;
    }
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"folder"});
    EXPECT_TRUE(folderEntries(dir + "/folder").empty());
    EXPECT_FALSE(OIIO::Filesystem::exists("/proc/focus_out.exr"));
}

TEST(HostileOutputs, AFullDiskLeavesNoPartialFile)
{
    const std::string dir = scratchDir();
    OIIO::ImageBuf noise = makeImage(256, 256, {"R", "G", "B", "A", "Z"});
    OIIO::ImageBufAlgo::noise(noise, "uniform", 0.0f, 1.0f, false);
    writeExr(noise, dir + "/in.exr");
    // A file-size limit stands in for a full disk: the write fails partway through, as it would there.
    const auto r = focus::test::runFocustoolWithFileSizeLimit({dir + "/in.exr", "-o:type=float", dir + "/out.exr"},
                                                              64 * 1024);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"in.exr"});
}

TEST(HostileThreads, OneAndTwoThreadsWriteTheSameBytes)
{
    const std::string dir = scratchDir();
    for (const char* threads : {"1", "2"}) {
        // SOURCE_DATE_EPOCH: the header's DateTime, otherwise the clock's, is then the same too; no ImageHistory
        // naming each run's own output.
        const auto r = runFocustool({"--nosoftwareattrib", "--threads", threads, "--samplescene:width=96:height=64", kLens,
                                     "--defocus:psf=lommel", "-o:type=float", dir + "/out" + threads + ".exr"},
                                    {"SOURCE_DATE_EPOCH=1700000000"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
    }
    const std::string one = fileBytes(dir + "/out1.exr"), two = fileBytes(dir + "/out2.exr");
    EXPECT_FALSE(one.empty());
    EXPECT_TRUE(one == two) << "the outputs of 1 and 2 threads differ";
}

}  // namespace
