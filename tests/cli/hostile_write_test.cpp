// Outputs under hostile conditions: a full disk (a file-size limit) for every kind of output, concurrent
// writers, a temporary name planted with a symlink, long names, and destinations that cannot be files. An
// output appears whole or not at all, the file it replaces survives a failure, and the message says why.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "focus/volume.h"

using focus::test::fileBytes;
using focus::test::folderEntries;
using focus::test::lineCount;
using focus::test::runFocustool;
using focus::test::runFocustoolWithFileSizeLimit;
using focus::test::sample;
using focus::test::scratchDir;

namespace {

/// A file-size limit below every output written here.
constexpr uint64_t kFullDisk_bytes = 32 * 1024;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(HostileWrites, AFailedImageWriteKeepsTheFileItWouldReplaceAndFails)
{
    // libpng hides write errors and libjpeg's default handler exits the process on one: neither may replace the
    // destination with a truncated file, exit 0, or leave its temporary file.
    for (const char* name : {"ok.png", "ok.jpg", "ok.exr"}) {
        SCOPED_TRACE(name);
        const std::string dir = scratchDir(), path = dir + "/" + name;
        const std::vector<std::string> args = {sample("scene.exr"), "-o", path};
        ASSERT_EQ(runFocustool(args).exitCode, 0);
        const std::string before = fileBytes(path);
        ASSERT_GT(before.size(), kFullDisk_bytes);
        const auto r = runFocustoolWithFileSizeLimit(args, kFullDisk_bytes);
        EXPECT_EQ(r.exitCode, 1) << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_TRUE(contains(r.err, path + ": cannot write it: File too large")) << r.err;
        EXPECT_TRUE(fileBytes(path) == before) << "the old file was replaced";
        EXPECT_EQ(folderEntries(dir), std::vector<std::string>{name});
    }
}

TEST(HostileWrites, MakefogWritesAtomicallyAndChecked)
{
    const std::string dir = scratchDir(), path = dir + "/old.vdb";
    ASSERT_EQ(runFocustool({"--makefog:voxel=0.05", path}).exitCode, 0);
    const std::string before = fileBytes(path);
    // A fog of 100³ voxels makes a file of megabytes, far past the limit.
    const auto r = runFocustoolWithFileSizeLimit({"--makefog:voxel=0.02", path}, kFullDisk_bytes);
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_TRUE(contains(r.err, "cannot write it: File too large")) << r.err;
    EXPECT_TRUE(fileBytes(path) == before) << "the old file was replaced";
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"old.vdb"});

    const auto full = runFocustool({"--makefog", "/dev/full"});
    EXPECT_EQ(full.exitCode, 1) << full.err;
    EXPECT_TRUE(contains(full.err, "/dev/full: is not a regular file")) << full.err;
}

TEST(HostileWrites, ConcurrentWritersNeverTearAFile)
{
    // Two writers of different fogs to one path, started together: whichever renames last wins, and the file
    // is always the whole of one of them.
    const std::string dir = scratchDir(), path = dir + "/fog.vdb";
    const std::string writer = std::string("'") + FOCUSTOOL_EXE + "' --makefog:voxel=";
    for (int round = 0; round < 8; ++round) {
        SCOPED_TRACE(round);
        const std::string both = writer + "0.025 '" + path + "' & " + writer + "0.02 '" + path + "' & wait";
        ASSERT_EQ(std::system(("bash -c \"" + both + "\"").c_str()), 0);
        focus::FogVolume fog;
        std::string error;
        ASSERT_TRUE(focus::readFogVolume(path, {}, fog, &error)) << error;
        EXPECT_TRUE(std::abs(fog.voxelSize - 0.025) < 1e-9 || std::abs(fog.voxelSize - 0.02) < 1e-9)
            << fog.voxelSize;
        EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"fog.vdb"});
    }
}

TEST(HostileWrites, AReaderNeverSeesAPartialFile)
{
    // While a large fog is written over a small one, the destination is always one of the two whole files.
    const std::string dir = scratchDir(), path = dir + "/fog.vdb";
    ASSERT_EQ(runFocustool({"--makefog:voxel=0.1", path}).exitCode, 0);
    std::set<off_t> sizes = {off_t(fileBytes(path).size())};
    const std::string voxel = "--makefog:voxel=0.01";
    const char* argv[] = {FOCUSTOOL_EXE, voxel.c_str(), path.c_str(), nullptr};
    pid_t writer = 0;
    ASSERT_EQ(posix_spawn(&writer, FOCUSTOOL_EXE, nullptr, nullptr, const_cast<char* const*>(argv), environ), 0);
    int status = 0;
    while (waitpid(writer, &status, WNOHANG) == 0) {
        struct stat st {};
        if (stat(path.c_str(), &st) == 0)
            sizes.insert(st.st_size);
    }
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    const off_t written = off_t(fileBytes(path).size());
    sizes.insert(written);
    EXPECT_EQ(sizes.size(), 2u) << "sizes seen: " << ::testing::PrintToString(sizes);
    EXPECT_EQ(*sizes.rbegin(), written);
}

TEST(HostileWrites, APlantedSymlinkIsNeverFollowed)
{
    // Another user of a shared folder plants symlinks at the temporary names a writer might use; the writer must
    // neither follow one nor leave the destination a symlink. Names of the form ".NAME.focus-PID.ext" were
    // predictable: every PID from this one on is planted.
    const std::string dir = scratchDir(), victimDir = scratchDir(), victim = victimDir + "/victim.txt";
    focus::test::writeFileBytes(victim, "precious\n");
    std::vector<std::string> planted;
    for (int pid = getpid(); pid < getpid() + 4000; ++pid) {
        const std::string name = ".out.exr.focus-" + std::to_string(pid) + ".exr";
        ASSERT_EQ(symlink(victim.c_str(), (dir + "/" + name).c_str()), 0);
        planted.push_back(name);
    }
    const mode_t umaskNow = umask(022);
    const auto r = runFocustool({"--samplescene:width=16:height=16", "-o", dir + "/out.exr"});
    umask(umaskNow);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(fileBytes(victim), "precious\n");
    struct stat st {};
    ASSERT_EQ(lstat((dir + "/out.exr").c_str(), &st), 0);
    EXPECT_TRUE(S_ISREG(st.st_mode));
    EXPECT_EQ(st.st_mode & 0777, 0644u) << "mode 0666 less the umask";
    planted.push_back("out.exr");
    std::sort(planted.begin(), planted.end());
    EXPECT_EQ(folderEntries(dir), planted);
}

TEST(HostileWrites, TheLongestNamesAFolderHoldsCanBeWritten)
{
    // 244 characters of the 255 a name may have: the temporary file's name must still fit.
    const std::string dir = scratchDir(), name = std::string(240, 'f') + ".exr";
    const auto r = runFocustool({"--samplescene:width=16:height=16", "-o", dir + "/" + name});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{name});
}

TEST(HostileWrites, DestinationsThatCannotBeWrittenSayWhy)
{
    const std::string dir = scratchDir();
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        {{"-o", "/dev/full"}, "/dev/full: is not a regular file"},
        {{"-o", "/dev/null"}, "/dev/null: is not a regular file"},
        {{"-o", dir + "/out.xyz"}, "out.xyz: unknown output format '.xyz'"},
        {{"-o", dir + "/out"}, "out: has no extension to choose the file format by"},
        {{"-o:type=double", dir + "/out.exr"}, "out.exr: openexr files cannot hold double pixels"},
        {{"-o:type=float", dir + "/out.png"}, "out.png: png files cannot hold float pixels"},
    };
    for (const auto& [output, expected] : cases) {
        std::vector<std::string> args = {"--samplescene:width=16:height=16"};
        args.insert(args.end(), output.begin(), output.end());
        const auto r = runFocustool(args);
        EXPECT_EQ(r.exitCode, 1) << output.back() << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << r.err;
        EXPECT_TRUE(contains(r.err, expected)) << r.err;
    }
    EXPECT_TRUE(folderEntries(dir).empty());
}

}  // namespace
