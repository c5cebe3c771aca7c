#include "io/atomic_file.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <pthread.h>
#include <random>
#include <sys/stat.h>
#include <unistd.h>

#include "focus/image_io.h"

namespace focus {

namespace {

/// The temporary file being written, where a signal handler can reach it without allocating. One at a time:
/// focustool writes its outputs in turn.
char g_unfinished[4096];
volatile std::sig_atomic_t g_hasUnfinished = 0;

void markUnfinished(const std::string& temporary)
{
    if (temporary.size() >= sizeof(g_unfinished))
        return;
    std::memcpy(g_unfinished, temporary.c_str(), temporary.size() + 1);
    g_hasUnfinished = 1;
}

/// "" for a destination a file may replace (absent, or a regular file), else why not.
std::string destinationProblem(const std::string& path)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        return errno == ENOENT ? "" : std::strerror(errno);
    if (S_ISDIR(st.st_mode))
        return "is a folder; name a file to write";
    if (!S_ISREG(st.st_mode))
        return "is not a regular file (a device, a pipe or a socket); name a file to write";
    return "";
}

/// ".fo-" and six random letters or digits, then the destination's extension, which keeps choosing the format.
std::string temporaryName(const std::string& extension, std::mt19937_64& random)
{
    static const char kLetters[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    std::string name = ".fo-";
    for (int i = 0; i < 6; ++i)
        name += kLetters[random() % (sizeof(kLetters) - 1)];
    return name + extension;
}

/// Syncs the folder, so the rename itself survives a crash. Where the folder cannot be opened or synced
/// (some file systems refuse), the file is complete and in place already: nothing is lost by going on.
void syncFolder(const std::string& folder)
{
    const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
}

}  // namespace

void removeUnfinishedOutput()
{
    if (g_hasUnfinished)
        ::unlink(g_unfinished);
}

namespace detail {

AtomicFile::~AtomicFile()
{
    if (fd_ >= 0)
        ::close(fd_);
    if (!committed_)
        removeTemporary();
}

void AtomicFile::removeTemporary()
{
    if (temporary_.empty())
        return;
    g_hasUnfinished = 0;
    ::unlink(temporary_.c_str());
    temporary_.clear();
}

bool AtomicFile::abandon(const std::string& why, std::string* error)
{
    removeTemporary();
    return fail(why, error);
}

bool AtomicFile::fail(const std::string& why, std::string* error) const
{
    if (error)
        *error = destination_ + ": " + OIIO::Strutil::replace(why, "\n", " ", true);
    return false;
}

bool AtomicFile::create(const std::string& destination, std::string* error)
{
    destination_ = destination;
    if (const std::string problem = destinationProblem(destination); !problem.empty())
        return fail(problem, error);
    const std::string folder = OIIO::Filesystem::parent_path(destination);
    const std::string extension = OIIO::Filesystem::extension(destination);
    std::mt19937_64 random{std::random_device{}()};
    for (int attempt = 0; attempt < 100; ++attempt) {
        const std::string name = temporaryName(extension, random);
        const std::string path = folder.empty() ? name : folder + "/" + name;
        // Mode 0666: the kernel applies the umask, as it does for any file a program creates. The stopping
        // signals wait while the file is created and named for removeUnfinishedOutput(), so that one arriving
        // in between cannot leave it behind.
        sigset_t stopping, previous;
        sigemptyset(&stopping);
        for (int signal : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGUSR1})
            sigaddset(&stopping, signal);
        pthread_sigmask(SIG_BLOCK, &stopping, &previous);
        fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        const int openErrno = errno;
        if (fd_ >= 0)
            markUnfinished(path);
        pthread_sigmask(SIG_SETMASK, &previous, nullptr);
        errno = openErrno;
        if (fd_ >= 0) {
            temporary_ = path;
            return true;
        }
        if (errno != EEXIST)
            return fail(std::string("cannot create a file in its folder: ") + std::strerror(errno), error);
    }
    return fail("cannot create a file of a fresh name in its folder", error);
}

size_t AtomicFile::writeAt(const void* data, size_t size, int64_t offset)
{
    const std::lock_guard<std::mutex> lock(mutex_);
    const char* bytes = static_cast<const char*>(data);
    for (size_t done = 0; done < size && writeErrno_ == 0;) {
        const ssize_t n = ::pwrite(fd_, bytes + done, size - done, offset + int64_t(done));
        if (n > 0)
            done += size_t(n);
        else if (n < 0 && errno != EINTR)
            writeErrno_ = errno;
        else if (n == 0)
            writeErrno_ = EIO;
    }
    if (writeErrno_ == 0)
        end_ = std::max(end_, uint64_t(offset) + size);
    return size;
}

size_t AtomicFile::readAt(void* data, size_t size, int64_t offset) const
{
    const std::lock_guard<std::mutex> lock(mutex_);
    if (writeErrno_ != 0)
        return 0;
    const ssize_t n = ::pread(fd_, data, size, offset);
    return n > 0 ? size_t(n) : 0;
}

uint64_t AtomicFile::size() const
{
    const std::lock_guard<std::mutex> lock(mutex_);
    return end_;
}

bool AtomicFile::commit(const std::function<std::string(const std::string&)>& problemReadingBack,
                        std::string* error)
{
    // A full disk or a quota shows at the write, or only at fsync or close on network file systems.
    struct stat st {};
    if (writeErrno_ == 0 && ::fsync(fd_) != 0)
        writeErrno_ = errno;
    if (writeErrno_ == 0 && ::fstat(fd_, &st) != 0)
        writeErrno_ = errno;
    if (::close(fd_) != 0 && writeErrno_ == 0)
        writeErrno_ = errno;
    fd_ = -1;
    if (writeErrno_ != 0)
        return abandon(std::string("cannot write it: ") + std::strerror(writeErrno_), error);
    if (st.st_size == 0)
        return abandon("the writer wrote nothing", error);
    if (const std::string problem = problemReadingBack(temporary_); !problem.empty())
        return abandon("the file written does not read back: " + problem, error);
    if (::rename(temporary_.c_str(), destination_.c_str()) != 0)
        return abandon(std::string("cannot rename the finished file into place: ") + std::strerror(errno), error);
    committed_ = true;
    g_hasUnfinished = 0;
    syncFolder(OIIO::Filesystem::parent_path(destination_));
    return true;
}

AtomicFileProxy::AtomicFileProxy(AtomicFile& file) : IOProxy(file.temporaryPath(), Write), file_(file) {}

size_t AtomicFileProxy::write(const void* data, size_t size)
{
    const size_t n = file_.writeAt(data, size, m_pos);
    m_pos += int64_t(n);
    return n;
}

size_t AtomicFileProxy::pwrite(const void* data, size_t size, int64_t offset)
{
    return file_.writeAt(data, size, offset);
}

size_t AtomicFileProxy::read(void* data, size_t size)
{
    const size_t n = file_.readAt(data, size, m_pos);
    m_pos += int64_t(n);
    return n;
}

size_t AtomicFileProxy::pread(void* data, size_t size, int64_t offset) { return file_.readAt(data, size, offset); }

size_t AtomicFileProxy::size() const { return size_t(file_.size()); }

AtomicFileStreambuf::AtomicFileStreambuf(AtomicFile& file) : file_(file)
{
    setp(buffer_, buffer_ + sizeof(buffer_));
}

AtomicFileStreambuf::~AtomicFileStreambuf() { flushBuffer(); }

void AtomicFileStreambuf::flushBuffer()
{
    const size_t pending = size_t(pptr() - pbase());
    if (pending > 0)
        file_.writeAt(pbase(), pending, position_);
    position_ += int64_t(pending);
    setp(buffer_, buffer_ + sizeof(buffer_));
}

AtomicFileStreambuf::int_type AtomicFileStreambuf::overflow(int_type c)
{
    flushBuffer();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
        *pptr() = traits_type::to_char_type(c);
        pbump(1);
    }
    return traits_type::not_eof(c);
}

std::streamsize AtomicFileStreambuf::xsputn(const char* data, std::streamsize size)
{
    if (size < epptr() - pptr())
        return std::streambuf::xsputn(data, size);
    flushBuffer();
    file_.writeAt(data, size_t(size), position_);
    position_ += size;
    return size;
}

int AtomicFileStreambuf::sync()
{
    flushBuffer();
    return 0;
}

AtomicFileStreambuf::pos_type AtomicFileStreambuf::seekoff(off_type offset, std::ios_base::seekdir from,
                                                           std::ios_base::openmode)
{
    flushBuffer();
    const int64_t base = from == std::ios_base::beg   ? 0
                         : from == std::ios_base::cur ? position_
                                                      : int64_t(file_.size());
    if (base + offset < 0)
        return pos_type(off_type(-1));
    position_ = base + offset;
    return pos_type(position_);
}

AtomicFileStreambuf::pos_type AtomicFileStreambuf::seekpos(pos_type position, std::ios_base::openmode which)
{
    return seekoff(off_type(position), std::ios_base::beg, which);
}

}  // namespace detail

}  // namespace focus
