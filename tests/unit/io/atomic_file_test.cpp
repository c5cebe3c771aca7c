// Tests of src/io/atomic_file.cpp: the temporary file every output is written through.
#include "io/atomic_file.h"

#include <gtest/gtest.h>

#include <csignal>
#include <ostream>
#include <regex>
#include <sys/resource.h>
#include <sys/stat.h>

#include "test_support.h"

using focus::detail::AtomicFile;
using focus::test::fileBytes;
using focus::test::folderEntries;
using focus::test::scratchDir;

namespace {

const auto kReadsBack = [](const std::string&) { return std::string(); };

TEST(AtomicFile, CommitRenamesAWholeFileOverTheDestination)
{
    const std::string dir = scratchDir(), path = dir + "/out.exr";
    focus::test::writeFileBytes(path, "old");
    AtomicFile file;
    std::string error;
    ASSERT_TRUE(file.create(path, &error)) << error;
    const std::string name = OIIO::Filesystem::filename(file.temporaryPath());
    EXPECT_TRUE(std::regex_match(name, std::regex(R"(\.fo-[A-Za-z0-9]{6}\.exr)"))) << name;
    EXPECT_EQ(file.writeAt("new bytes", 9, 0), 9u);
    EXPECT_EQ(file.size(), 9u);
    EXPECT_EQ(fileBytes(path), "old");  // nothing shows before the commit
    ASSERT_TRUE(file.commit(kReadsBack, &error)) << error;
    EXPECT_EQ(fileBytes(path), "new bytes");
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"out.exr"});
}

TEST(AtomicFile, AnAbandonedFileLeavesNothing)
{
    const std::string dir = scratchDir();
    {
        AtomicFile file;
        ASSERT_TRUE(file.create(dir + "/out.png", nullptr));
        file.writeAt("partial", 7, 0);
    }
    EXPECT_TRUE(folderEntries(dir).empty());
}

TEST(AtomicFile, AFileThatDoesNotReadBackIsNotRenamed)
{
    const std::string dir = scratchDir();
    AtomicFile file;
    ASSERT_TRUE(file.create(dir + "/out.exr", nullptr));
    file.writeAt("x", 1, 0);
    std::string error;
    EXPECT_FALSE(file.commit([](const std::string&) { return std::string("it is not an image"); }, &error));
    EXPECT_EQ(error, dir + "/out.exr: the file written does not read back: it is not an image");
    EXPECT_TRUE(folderEntries(dir).empty());

    AtomicFile empty;
    ASSERT_TRUE(empty.create(dir + "/empty.exr", nullptr));
    EXPECT_FALSE(empty.commit(kReadsBack, &error));
    EXPECT_EQ(error, dir + "/empty.exr: the writer wrote nothing");
    EXPECT_TRUE(folderEntries(dir).empty());
}

TEST(AtomicFile, AFailedWriteIsReportedAtTheCommitAndKeepsTheOldFile)
{
    const std::string dir = scratchDir(), path = dir + "/out.exr";
    focus::test::writeFileBytes(path, "old");
    AtomicFile file;
    ASSERT_TRUE(file.create(path, nullptr));
    // A file-size limit fails the write with EFBIG, as a full disk fails it with ENOSPC.
    const auto previousHandler = std::signal(SIGXFSZ, SIG_IGN);
    rlimit previous{};
    getrlimit(RLIMIT_FSIZE, &previous);
    rlimit tight = previous;
    tight.rlim_cur = 4;
    ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &tight), 0);
    const size_t reported = file.writeAt("too long", 8, 0);
    setrlimit(RLIMIT_FSIZE, &previous);
    std::signal(SIGXFSZ, previousHandler);
    EXPECT_EQ(reported, 8u) << "a codec must not see the failure (libjpeg would exit)";
    char back[8];
    EXPECT_EQ(file.readAt(back, sizeof(back), 0), 0u);
    std::string error;
    EXPECT_FALSE(file.commit(kReadsBack, &error));
    EXPECT_EQ(error, path + ": cannot write it: File too large");
    EXPECT_EQ(fileBytes(path), "old");
    EXPECT_EQ(folderEntries(dir), std::vector<std::string>{"out.exr"});
}

TEST(AtomicFile, DestinationsThatAreNotFilesAreRefused)
{
    const std::string dir = scratchDir();
    std::string error;
    AtomicFile folder, device, nowhere;
    EXPECT_FALSE(folder.create(dir, &error));
    EXPECT_EQ(error, dir + ": is a folder; name a file to write");
    EXPECT_FALSE(device.create("/dev/full", &error));
    EXPECT_EQ(error, "/dev/full: is not a regular file (a device, a pipe or a socket); name a file to write");
    EXPECT_FALSE(nowhere.create(dir + "/missing/out.exr", &error));
    EXPECT_EQ(error, dir + "/missing/out.exr: cannot create a file in its folder: No such file or directory");
}

TEST(AtomicFile, TheStreamBufferSeeksAndWritesThrough)
{
    const std::string dir = scratchDir(), path = dir + "/out.vdb";
    AtomicFile file;
    ASSERT_TRUE(file.create(path, nullptr));
    {
        focus::detail::AtomicFileStreambuf buffer(file);
        std::ostream stream(&buffer);
        stream << "hello world";
        EXPECT_EQ(int(stream.tellp()), 11);
        stream.seekp(1);
        stream << 'E';
        stream.seekp(0, std::ios_base::end);
        stream << '!';
    }
    std::string error;
    ASSERT_TRUE(file.commit(kReadsBack, &error)) << error;
    EXPECT_EQ(fileBytes(path), "hEllo world!");
}

}  // namespace
