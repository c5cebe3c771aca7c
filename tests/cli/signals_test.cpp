// Signals and pipes: the signals a scheduler or a user stops a job with remove the output being written before
// focustool ends by that signal; printing into a reader that has gone, or onto a full disk, fails with one line
// and status 1 instead of killing focustool without a word (SIGPIPE) or passing unnoticed.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

using focus::test::lineCount;
using focus::test::scratchDir;

namespace {

/// Starts focustool with `args`, its stdout on `stdoutFd` and its stderr into `errPath`; no core files.
pid_t startFocustool(const std::vector<std::string>& args, int stdoutFd, const std::string& errPath)
{
    std::vector<char*> argv{const_cast<char*>(FOCUSTOOL_EXE)};
    for (const std::string& a : args)
        argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        const rlimit noCore{0, 0};
        setrlimit(RLIMIT_CORE, &noCore);
        const int errFd = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(stdoutFd, STDOUT_FILENO);
        dup2(errFd, STDERR_FILENO);
        execv(FOCUSTOOL_EXE, argv.data());
        _exit(127);
    }
    return pid;
}

/// Runs focustool with its stdout a pipe nobody reads any more; returns its wait status, its stderr in `err`.
int runIntoClosedPipe(const std::vector<std::string>& args, std::string& err)
{
    int fds[2];
    EXPECT_EQ(pipe(fds), 0);
    close(fds[0]);  // the reader is gone before focustool prints
    const std::string errPath = scratchDir() + "/err.txt";
    const pid_t pid = startFocustool(args, fds[1], errPath);
    close(fds[1]);
    int status = 0;
    waitpid(pid, &status, 0);
    err = focus::test::fileContents(errPath);
    return status;
}

TEST(Pipes, PrintingIntoAPipeWhoseReaderHasGoneFailsWithOneLine)
{
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--lensinfo:focal=50:fstop=2:focus=3"},
          std::vector<std::string>{"--samplescene:width=16:height=8", "--lens:focal=35:fstop=2:focus=2",
                                   "--refocus:spp=1", "--stats"}}) {
        std::string err;
        const int status = runIntoClosedPipe(args, err);
        ASSERT_TRUE(WIFEXITED(status)) << args.back() << ": ended by signal " << WTERMSIG(status);
        EXPECT_EQ(WEXITSTATUS(status), 1) << args.back();
        EXPECT_EQ(lineCount(err), 1) << err;
        EXPECT_NE(err.find("the printed output cannot be written: Broken pipe"), std::string::npos) << err;
    }
}

TEST(Pipes, PrintingOntoAFullDiskFailsWithOneLine)
{
    const std::string errPath = scratchDir() + "/err.txt";
    for (const char* what : {"--lensinfo:focal=50:fstop=2:focus=3", "--version", "--help"}) {
        const std::string command = std::string(FOCUSTOOL_EXE) + " " + what + " >/dev/full 2>" + errPath;
        const int status = std::system(command.c_str());
        ASSERT_TRUE(WIFEXITED(status)) << what;
        EXPECT_EQ(WEXITSTATUS(status), 1) << what;
        const std::string err = focus::test::fileContents(errPath);
        EXPECT_EQ(lineCount(err), 1) << err;
        EXPECT_NE(err.find("cannot be written: No space left on device"), std::string::npos) << what << ": " << err;
    }
}

TEST(Signals, StoppingSignalsRemoveTheOutputBeingWrittenAndEndByThatSignal)
{
    for (int signal : {SIGQUIT, SIGUSR1, SIGTERM}) {
        const std::string dir = scratchDir();
        const std::string outDir = dir + "/out";
        std::string why;
        ASSERT_TRUE(OIIO::Filesystem::create_directory(outDir, why)) << why;
        const pid_t pid = startFocustool({"--samplescene:width=2048:height=2048:supersample=1", "-o:type=float",
                                          outDir + "/big.exr"},
                                         STDOUT_FILENO, dir + "/err.txt");
        // The temporary file appears when the write begins; signal then, while it is being written.
        std::vector<std::string> entries;
        const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(120);
        while (entries.empty() && std::chrono::steady_clock::now() < giveUp && waitpid(pid, nullptr, WNOHANG) == 0) {
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            OIIO::Filesystem::get_directory_entries(outDir, entries);
        }
        ASSERT_FALSE(entries.empty()) << "no write was seen to begin: " << focus::test::fileContents(dir + "/err.txt");
        kill(pid, signal);
        int status = 0;
        waitpid(pid, &status, 0);
        ASSERT_TRUE(WIFSIGNALED(status)) << strsignal(signal) << ": exit " << WEXITSTATUS(status);
        EXPECT_EQ(WTERMSIG(status), signal) << strsignal(signal);
        entries.clear();
        OIIO::Filesystem::get_directory_entries(outDir, entries);
        EXPECT_TRUE(entries.empty()) << strsignal(signal) << " left " << entries.front();
    }
}

}  // namespace
