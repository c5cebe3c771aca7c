#include "io/input_file.h"

#include <cerrno>
#include <cstring>
#include <sys/stat.h>

namespace focus::detail {

std::string inputFileProblem(const std::string& path, const std::string& what)
{
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        return errno == ENOENT ? "no such file" : std::strerror(errno);
    if (S_ISDIR(st.st_mode))
        return "is a folder, not " + what;
    if (!S_ISREG(st.st_mode))
        return "is not a regular file (a device or a pipe)";
    return "";
}

}  // namespace focus::detail
