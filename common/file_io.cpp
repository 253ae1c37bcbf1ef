#include "common/file_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>
#include <vector>

#include "common/error.h"

namespace rc5d {

namespace fs = std::filesystem;

std::string read_file(const fs::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);
    if (status.type() == fs::file_type::not_found) throw_bad_input(name, "no such file");
    if (ec) throw_bad_input(name, "cannot open: " + ec.message());
    if (fs::is_directory(status)) throw_bad_input(name, "is a directory, not a file");

    std::ifstream in(path, std::ios::binary);
    if (!in) throw_bad_input(name, std::string("cannot open: ") + std::strerror(errno));
    std::string bytes;
    // Only a regular file is sized and read at once: a pipe cannot seek.
    std::streamoff size = -1;
    if (fs::is_regular_file(status)) {
        in.seekg(0, std::ios::end);
        size = in.tellg();
        in.seekg(0, std::ios::beg);
    }
    if (size > 0) {
        bytes.resize(static_cast<std::size_t>(size));
        in.read(bytes.data(), size);
        if (in.gcount() != size) throw_bad_input(name, "the file changed size while being read");
    } else {
        // A pipe, a device, or a file that does not know its size (/proc):
        // in pieces. Reading stops at a NUL byte, which no text has, so that
        // /dev/zero or /dev/urandom end in the text check's "binary data"
        // error, not in an endless read.
        char buffer[1 << 16];
        while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
            const auto got = static_cast<std::size_t>(in.gcount());
            bytes.append(buffer, got);
            if (std::memchr(buffer, 0, got) != nullptr) break;
        }
    }
    if (in.bad()) throw_bad_input(name, "read error");
    return bytes;
}

void check_output_path(const fs::path& path) {
    const std::string name = path.string();
    if (name.empty()) throw_bad_input("''", "an empty output file name");
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw_bad_input(name, "is a directory, not a file name");
    const fs::path parent = path.has_parent_path() ? path.parent_path() : fs::path(".");
    if (!fs::exists(parent, ec)) {
        throw_bad_input(name, "folder '" + parent.string() + "' does not exist");
    }
    if (!fs::is_directory(parent, ec)) {
        throw_bad_input(name, "'" + parent.string() + "' is not a folder");
    }
}

namespace {

// A name that no other writer in this or another process picks, in the
// same folder (so that the rename is atomic) and short (a name of its own,
// not the file's plus a suffix, which a file name near the length limit
// would push past it).
fs::path temporary_name(const fs::path& path) {
    static std::atomic<unsigned> counter{0};
    return path.parent_path() /
           (".rc5d-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tmp");
}

[[noreturn]] void fail_write(const fs::path& path, const fs::path& tmp, int fd, int error) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw_failure(path.string(), std::string("cannot write: ") + std::strerror(error));
}

// Writes `bytes` to a new temporary file for `path`, flushed to disk, and
// returns its name; throws kFailure, leaving no temporary, when it cannot.
fs::path write_temporary(const fs::path& path, std::span<const std::byte> bytes) {
    const fs::path tmp = temporary_name(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) throw_failure(path.string(), std::string("cannot create: ") + std::strerror(errno));
    const auto* data = reinterpret_cast<const char*>(bytes.data());
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t written = ::write(fd, data, left);
        if (written < 0) {
            if (errno == EINTR) continue;
            fail_write(path, tmp, fd, errno);
        }
        data += written;
        left -= static_cast<std::size_t>(written);
    }
    // On disk before the rename, so that a crash leaves the old file or
    // the whole new one.
    if (::fsync(fd) != 0 && errno != EINVAL) fail_write(path, tmp, fd, errno);
    if (::close(fd) != 0) fail_write(path, tmp, -1, errno);
    return tmp;
}

}  // namespace

void write_files_atomic(std::span<const OutputFile> files) {
    std::vector<fs::path> written;
    const auto remove_written = [&] {
        for (const fs::path& tmp : written) ::unlink(tmp.c_str());
    };
    try {
        for (const OutputFile& f : files) written.push_back(write_temporary(f.path, f.bytes));
    } catch (...) {
        remove_written();
        throw;
    }
    for (std::size_t k = 0; k < files.size(); ++k) {
        if (::rename(written[k].c_str(), files[k].path.c_str()) != 0) {
            const int error = errno;
            // Those before are in place; fail_write removes this one.
            const fs::path failed = written[k];
            written.erase(written.begin(), written.begin() + std::ptrdiff_t(k + 1));
            remove_written();
            fail_write(files[k].path, failed, -1, error);
        }
    }
}

void write_file_atomic(const fs::path& path, std::span<const std::byte> bytes) {
    const OutputFile file{path, bytes};
    write_files_atomic({&file, 1});
}

void write_file_atomic(const fs::path& path, std::string_view text) {
    write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

}  // namespace rc5d
