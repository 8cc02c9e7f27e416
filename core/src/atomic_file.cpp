#include "hm/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace hm {

Status writeFileAtomically(const std::string &path, const std::string &bytes)
{
    std::string temp = path + ".tmp.XXXXXX";
    const int fd = ::mkstemp(temp.data());
    if (fd < 0)
        return makeError(path + ": cannot create a temporary file beside it: " +
                         std::strerror(errno));
    // mkstemp creates the file 0600; a configuration is not secret, let the usual tools read it.
    (void)::fchmod(fd, 0644);

    auto fail = [&](const std::string &what, int error_number) -> Status {
        ::close(fd);
        ::unlink(temp.c_str());
        return makeError(path + ": " + what + ": " + std::strerror(error_number));
    };
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return fail("writing the temporary file failed", errno);
        }
        done += static_cast<std::size_t>(n);
    }
    // Without fsync the rename could reach the disk before the data, and a power cut would leave
    // the new name on an empty file.
    if (::fsync(fd) != 0)
        return fail("flushing the temporary file failed", errno);
    if (::close(fd) != 0) {
        const int saved = errno;
        ::unlink(temp.c_str());
        return makeError(path + ": closing the temporary file failed: " + std::strerror(saved));
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        const int saved = errno;
        ::unlink(temp.c_str());
        return makeError(path + ": cannot replace the file: " + std::strerror(saved));
    }
    // Make the rename itself durable; best effort, the new file is already in place.
    const std::size_t slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
    const int dir_fd = ::open(dir.c_str(), O_RDONLY);
    if (dir_fd >= 0) {
        (void)::fsync(dir_fd);
        ::close(dir_fd);
    }
    return Status::success();
}

} // namespace hm
