// Outputs that appear whole or not at all, whatever their writer: a hidden temporary file of a random name in the
// destination's folder, every write to it checked, synced and read back before it is renamed over the destination.
// The image writer (image_io.cpp) and the VDB writer (volume/vdb/fog_grids.cpp) both write through it.
#pragma once
#include <cstdint>
#include <functional>
#include <mutex>
#include <streambuf>
#include <string>

#include <OpenImageIO/filesystem.h>

namespace focus::detail {

class AtomicFile {
public:
    AtomicFile() = default;
    /// Removes the temporary file unless commit() renamed it into place.
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    /// Refuses a destination that is a folder or exists as anything but a regular file (a device such as
    /// /dev/full, a pipe), then creates ".fo-XXXXXX.ext" beside it: a random name, O_CREAT | O_EXCL |
    /// O_NOFOLLOW, so a file or symlink planted there is never followed or reused, mode 0666 less the umask,
    /// and short, so any name the folder holds still has room for it. False with a one-line *error naming
    /// the destination.
    bool create(const std::string& destination, std::string* error);

    const std::string& destination() const { return destination_; }
    const std::string& temporaryPath() const { return temporary_; }

    /// Writes `size` bytes at `offset`. The first failure's errno is kept for commit() and nothing more is
    /// written, yet the call still returns `size`: some codecs cannot survive a failed write (libjpeg's
    /// default handler exits the process), so they run to their end and commit() reports why the file failed.
    size_t writeAt(const void* data, size_t size, int64_t offset);
    /// Reads back what was written (some writers reread their headers); 0 after a failed write.
    size_t readAt(void* data, size_t size, int64_t offset) const;
    /// The end of what has been written, bytes.
    uint64_t size() const;

    /// Syncs and closes the temporary file, checks every write succeeded and the file is not empty, asks
    /// `problemReadingBack(temporaryPath())` for why the file does not read back (empty: it does), and only
    /// then renames it over the destination and syncs the folder. False with a one-line *error naming the
    /// destination; the temporary file is removed.
    bool commit(const std::function<std::string(const std::string&)>& problemReadingBack, std::string* error);

private:
    bool fail(const std::string& why, std::string* error) const;
    /// Removes the temporary file, then fail().
    bool abandon(const std::string& why, std::string* error);
    void removeTemporary();

    std::string destination_;
    std::string temporary_;
    int fd_ = -1;
    mutable std::mutex mutex_;  ///< writers may pwrite from several threads
    int writeErrno_ = 0;
    uint64_t end_ = 0;
    bool committed_ = false;
};

/// An OIIO IOProxy writing into an AtomicFile, for ImageOutput::set_ioproxy.
class AtomicFileProxy final : public OIIO::Filesystem::IOProxy {
public:
    explicit AtomicFileProxy(AtomicFile& file);
    const char* proxytype() const override { return "focus::AtomicFile"; }
    size_t write(const void* data, size_t size) override;
    size_t pwrite(const void* data, size_t size, int64_t offset) override;
    size_t read(void* data, size_t size) override;
    size_t pread(void* data, size_t size, int64_t offset) override;
    size_t size() const override;

private:
    AtomicFile& file_;
};

/// A seekable std::streambuf writing into an AtomicFile, for writers that take a std::ostream (OpenVDB).
class AtomicFileStreambuf final : public std::streambuf {
public:
    explicit AtomicFileStreambuf(AtomicFile& file);
    ~AtomicFileStreambuf() override;

protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* data, std::streamsize size) override;
    int sync() override;
    pos_type seekoff(off_type offset, std::ios_base::seekdir from, std::ios_base::openmode which) override;
    pos_type seekpos(pos_type position, std::ios_base::openmode which) override;

private:
    void flushBuffer();

    AtomicFile& file_;
    int64_t position_ = 0;  ///< of the buffer's first byte in the file
    char buffer_[1 << 16];
};

}  // namespace focus::detail
