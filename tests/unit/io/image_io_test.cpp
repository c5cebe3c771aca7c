#include "focus/image_io.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>

#include <fstream>
#include <iterator>

#include "test_support.h"

using focus::test::makeImage;
using focus::test::scratchDir;

namespace {

OIIO::ImageBuf constantImage(int width, int height, int channels, const std::string& compression,
                             const std::string& format, int tile)
{
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc(format));
    spec.attribute("compression", compression);
    spec.tile_width = spec.tile_height = tile;
    OIIO::ImageBuf buf(spec);
    OIIO::ImageBufAlgo::zero(buf);  // the most compressible content: the highest ratio a codec reaches
    return buf;
}

TEST(ImageIo, EveryCodecAndLayoutPassesTheChecks)
{
    const std::string dir = scratchDir();
    for (const char* compression : {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"})
        for (int tile : {0, 32})
            for (const char* format : {"half", "float"}) {
                SCOPED_TRACE(std::string(compression) + " " + format + (tile ? " tiled" : ""));
                const std::string path = dir + "/" + compression + format + std::to_string(tile) + ".exr";
                ASSERT_TRUE(constantImage(613, 97, 4, compression, format, tile).write(path));
                OIIO::ImageBuf back;
                std::string error;
                ASSERT_TRUE(focus::readImage(path, back, &error)) << error;
                EXPECT_EQ(back.spec().width, 613);
                EXPECT_EQ(back.spec().format, OIIO::TypeFloat);
            }
}

TEST(ImageIo, ChecksReportTheSpecWithoutReadingPixels)
{
    const std::string dir = scratchDir();
    focus::test::writeExr(makeImage(20, 10, {"R", "G", "B", "A", "Z"}), dir + "/a.exr");
    OIIO::ImageSpec spec;
    std::string error;
    ASSERT_TRUE(focus::checkImageFile(dir + "/a.exr", 0, 0, &error, &spec)) << error;
    EXPECT_EQ(spec.nchannels, 5);
    EXPECT_FALSE(focus::checkImageFile(dir + "/a.exr", 1, 0, &error));
    EXPECT_EQ(error, dir + "/a.exr: has no subimage 1 (it has 1)");
}

TEST(ImageIo, TheMemoryLimitIsCheckedBeforeReading)
{
    const std::string dir = scratchDir();
    focus::test::writeExr(makeImage(64, 64, {"R", "G", "B", "A"}), dir + "/a.exr");
    OIIO::ImageBuf buf;
    std::string error;
    // 64 × 64 × 4 channels: 64 KiB of float, 64 KiB on the way.
    EXPECT_FALSE(focus::readImage(dir + "/a.exr", buf, &error, 0, 100 << 10));
    EXPECT_NE(error.find("more than the memory limit of 100 KB"), std::string::npos) << error;
    EXPECT_FALSE(buf.initialized());
    EXPECT_TRUE(focus::readImage(dir + "/a.exr", buf, &error, 0, 200 << 10)) << error;
    EXPECT_GT(focus::defaultMaxMemory_bytes(), uint64_t(0));
}

TEST(ImageIo, OtherFormatsAreCheckedAgainstTheLimitToo)
{
    const std::string dir = scratchDir();
    ASSERT_TRUE(makeImage(64, 64, {"R", "G", "B"}).write(dir + "/a.png", OIIO::TypeUInt8));
    OIIO::ImageBuf buf;
    std::string error;
    EXPECT_FALSE(focus::readImage(dir + "/a.png", buf, &error, 0, 16 << 10));
    EXPECT_NE(error.find("memory limit"), std::string::npos) << error;
    EXPECT_TRUE(focus::readImage(dir + "/a.png", buf, &error)) << error;
    EXPECT_EQ(buf.nativespec().format, OIIO::TypeUInt8);  // the colour code reads the file's own type here
}

TEST(ImageIo, AReadDoesNotPinTheFileItRead)
{
    // Read, replace, read again: the second read sees the new file, not a cached header of the old one.
    const std::string dir = scratchDir();
    focus::test::writeExr(makeImage(8, 8, {"R"}), dir + "/a.exr");
    OIIO::ImageBuf buf;
    std::string error;
    ASSERT_TRUE(focus::readImage(dir + "/a.exr", buf, &error)) << error;
    ASSERT_TRUE(focus::writeImageAtomically(makeImage(16, 4, {"R", "G"}), dir + "/a.exr", &error)) << error;
    ASSERT_TRUE(focus::readImage(dir + "/a.exr", buf, &error)) << error;
    EXPECT_EQ(buf.spec().width, 16);
    EXPECT_EQ(buf.nchannels(), 2);
}

TEST(ImageIo, AFailedWriteLeavesNothing)
{
    const std::string dir = scratchDir();
    std::string error;
    EXPECT_FALSE(focus::writeImageAtomically(makeImage(4, 4, {"R"}), dir, &error));
    EXPECT_NE(error.find("is a folder"), std::string::npos) << error;
    EXPECT_FALSE(focus::writeImageAtomically(makeImage(4, 4, {"R"}), dir + "/x.exr", &error, "notatype"));
    std::vector<std::string> left;
    OIIO::Filesystem::get_directory_entries(dir, left);
    EXPECT_TRUE(left.empty());
    focus::removeUnfinishedOutput();  // nothing is being written: a no-op
}

/// Every file in tests/data/ is a crash the fuzzer found (fuzz/read_fuzzer.cpp): each must now read or be
/// refused with one line, and never take the process down.
TEST(ImageIo, FuzzerRegressionFilesAreReadOrRefused)
{
    std::vector<std::string> files;
    OIIO::Filesystem::get_directory_entries(std::string(FOCUS_SOURCE_DIR) + "/tests/data", files);
    for (const std::string& file : files) {
        SCOPED_TRACE(file);
        OIIO::ImageBuf buf;
        std::string error;
        if (!focus::readImage(file, buf, &error, 0, uint64_t(256) << 20)) {
            EXPECT_EQ(error.find('\n'), std::string::npos) << error;
        }
    }
}

/// A 19 x 13 image whose header claims tiles of 8 x 15007752 pixels (a fuzzer's find): OpenEXR and OIIO allocate
/// whole tiles, gigabytes here. The header check refuses it before decoding.
TEST(ImageIo, RefusesTilesNoWriterMakes)
{
    OIIO::ImageBuf buf;
    std::string error;
    EXPECT_FALSE(focus::readImage(std::string(FOCUS_SOURCE_DIR) + "/tests/data/fuzz_huge_tile_claim.exr", buf, &error));
    EXPECT_NE(error.find("claims tiles of 8 x 15007752 pixels on an image of 19 x 13"), std::string::npos) << error;
}

/// Tiles larger than their image are legal, and cost what whole tiles cost: the memory check weighs them.
TEST(ImageIo, WeighsTilesAgainstTheMemoryLimit)
{
    const std::string path = scratchDir() + "/tiled.exr";
    OIIO::ImageBuf image = makeImage(16, 16, {"R", "G", "B", "A"});
    image.set_write_tiles(256, 256);
    ASSERT_TRUE(image.write(path));
    OIIO::ImageBuf buf;
    std::string error;
    EXPECT_FALSE(focus::readImage(path, buf, &error, 0, uint64_t(1) << 20));
    EXPECT_NE(error.find("in tiles of 256 x 256"), std::string::npos) << error;
    EXPECT_NE(error.find("memory limit"), std::string::npos) << error;
    EXPECT_TRUE(focus::readImage(path, buf, &error, 0, uint64_t(64) << 20)) << error;
    EXPECT_EQ(buf.spec().width, 16);
}

}  // namespace
