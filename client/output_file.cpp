#include "output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace tessera::client {

namespace {

std::string cannot_write(const std::string& path, int error) {
    return "cannot write " + path + ": " + std::strerror(error);
}

// Writes everything, through partial writes and signals.
bool write_all(int fd, std::span<const std::uint8_t> bytes) {
    const std::uint8_t* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    return true;
}

// The permissions a newly created file gets (0666 less the umask); mkstemp makes 0600.
// Reading the umask means setting it: this runs before any worker thread exists.
mode_t new_file_mode() {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return 0666 & ~mask;
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
    if (path_ == "-") return;
    if (path_.empty() || path_.back() == '/') throw OutputError(cannot_write(path_, EISDIR));
    struct stat st {};
    if (::stat(path_.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
        throw OutputError(cannot_write(path_, EISDIR));
    }
    if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
        // A device or a pipe (/dev/null, /dev/full, a FIFO) is written in place: there is no
        // file to leave half-written, and renaming a temporary onto it would replace the
        // device node itself (as root) or fail beside it (/dev is not writable for users).
        fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
        if (fd_ < 0) throw OutputError(cannot_write(path_, errno));
        in_place_ = true;
        return;
    }
    const std::size_t slash = path_.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path_ : path_.substr(slash + 1);
    std::string temp = dir + "." + name + ".tmp-XXXXXX";
    std::vector<char> buffer(temp.begin(), temp.end());
    buffer.push_back('\0');
    fd_ = ::mkstemp(buffer.data());
    if (fd_ < 0) throw OutputError(cannot_write(path_, errno));
    temp_path_.assign(buffer.data());
    if (::fchmod(fd_, new_file_mode()) != 0) {
        const int error = errno;
        discard();
        throw OutputError(cannot_write(path_, error));
    }
}

OutputFile::~OutputFile() {
    discard();
}

void OutputFile::commit(std::span<const std::uint8_t> bytes) {
    if (path_ == "-") {
        if (!write_all(STDOUT_FILENO, bytes)) {
            throw OutputError("cannot write to standard output: " +
                              std::string(std::strerror(errno)));
        }
        return;
    }
    if (in_place_) {
        const bool written = write_all(fd_, bytes);
        const int error = errno;
        const int closed = ::close(fd_);
        fd_ = -1;
        if (!written || closed != 0)
            throw OutputError(cannot_write(path_, written ? errno : error));
        return;
    }
    if (temp_path_.empty()) throw OutputError(cannot_write(path_, EBADF));
    // fsync before rename: otherwise a crash soon after could leave the new name on empty
    // or partial data on some file systems.
    if (!write_all(fd_, bytes) || ::fsync(fd_) != 0) {
        const int error = errno;
        discard();
        throw OutputError(cannot_write(path_, error));
    }
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0 || ::rename(temp_path_.c_str(), path_.c_str()) != 0) {
        const int error = errno;
        discard();
        throw OutputError(cannot_write(path_, error));
    }
    temp_path_.clear();
}

void OutputFile::discard() noexcept {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    if (!temp_path_.empty()) {
        ::unlink(temp_path_.c_str());
        temp_path_.clear();
    }
}

}  // namespace tessera::client
