#include "common/file_io.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <system_error>
#include <vector>

#include "common/error.h"

namespace rc5d {

namespace fs = std::filesystem;

namespace {

// Closes a descriptor when it goes out of scope.
class Fd {
public:
    explicit Fd(int fd) : fd_(fd) {}
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() {
        if (fd_ >= 0) ::close(fd_);
    }
    [[nodiscard]] int get() const { return fd_; }
    // Closes now and reports close's error.
    int close() {
        const int result = ::close(fd_);
        fd_ = -1;
        return result;
    }

private:
    int fd_;
};

// A path the user typed is at fault for these (a name too long, a file
// where a folder should be, a place that takes no files for us); anything
// else (a full disk, an I/O error) is a failure of the run.
bool path_is_at_fault(int error) {
    return error == ENAMETOOLONG || error == ELOOP || error == ENOTDIR || error == EISDIR ||
           error == EACCES || error == EPERM || error == EROFS;
}

[[noreturn]] void throw_io(const fs::path& path, std::string_view what, int error) {
    const std::string problem = std::string(what) + ": " + std::strerror(error);
    if (path_is_at_fault(error)) throw_bad_input(path.string(), problem);
    throw_failure(path.string(), problem);
}

std::string size_text(std::uint64_t bytes) {
    if (bytes >= (std::uint64_t{1} << 30) && bytes % (std::uint64_t{1} << 30) == 0)
        return std::to_string(bytes >> 30) + " GiB";
    return std::to_string(bytes) + " bytes";
}

}  // namespace

// Inputs -----------------------------------------------------------------------

namespace {

// A FIFO is opened without waiting for a writer (O_NONBLOCK), and then:
//  - data at once, or a writer that has not written yet (read says EAGAIN):
//    it is read to its end, blocking, as slowly as the writer writes;
//  - no writer at all (read says end of file at once): a writer may still be
//    on its way (`mkfifo p; rc5d-cpu render p & cat s.obj > p`), so it waits
//    up to kPipeWriterWait for one to write or to close; when none does, the
//    input is an error rather than a hang.
// A pipe made by the shell, <(cat scene.obj) as /dev/fd/N, has its writer
// from the start. Returns the bytes read while deciding.
std::string wait_for_writer(int fd, const std::string& name) {
    char buffer[1 << 12];
    for (;;) {
        const ssize_t got = ::read(fd, buffer, sizeof buffer);
        if (got > 0) return std::string(buffer, static_cast<std::size_t>(got));
        if (got < 0 && errno == EAGAIN) return {};
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) throw_bad_input(name, std::string("read error: ") + std::strerror(errno));
        break;
    }
    const auto deadline = std::chrono::steady_clock::now() + kPipeWriterWait;
    for (;;) {
        const auto left = std::chrono::ceil<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        pollfd p{fd, POLLIN, 0};
        const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
        if (ready > 0) return {};  // data, or a writer that came and went: read on
        if (ready < 0 && errno != EINTR) {
            throw_bad_input(name, std::string("cannot wait: ") + std::strerror(errno));
        }
    }
    throw_bad_input(name, "a FIFO that no program writes to (waited " +
                              std::to_string(kPipeWriterWait.count() / 1000) + " s)");
}

std::string read_input(const fs::path& path, std::uint64_t max_bytes, bool text) {
    const std::string name = path.string();
    Fd fd(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY));
    if (fd.get() < 0) {
        if (errno == ENOENT) throw_bad_input(name, "no such file");
        throw_bad_input(name, std::string("cannot open: ") + std::strerror(errno));
    }
    struct stat st {};
    if (::fstat(fd.get(), &st) != 0) {
        throw_bad_input(name, std::string("cannot open: ") + std::strerror(errno));
    }
    if (S_ISDIR(st.st_mode)) throw_bad_input(name, "is a directory, not a file");
    std::string bytes;
    if (S_ISFIFO(st.st_mode)) bytes = wait_for_writer(fd.get(), name);
    const int flags = ::fcntl(fd.get(), F_GETFL);
    if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK) < 0) {
        throw_bad_input(name, std::string("cannot read: ") + std::strerror(errno));
    }
    constexpr std::size_t kPiece = 1 << 16;
    // The size is a hint only: /proc files say 0, and a file may grow. One
    // piece more, so that the read which finds the end does not regrow it.
    if (S_ISREG(st.st_mode) && st.st_size > 0) {
        bytes.reserve(static_cast<std::size_t>(
            std::min<std::uint64_t>(static_cast<std::uint64_t>(st.st_size), max_bytes) + kPiece));
    }
    for (;;) {
        const std::size_t old_size = bytes.size();
        bytes.resize(old_size + kPiece);
        const ssize_t got = ::read(fd.get(), bytes.data() + old_size, kPiece);
        if (got < 0) {
            bytes.resize(old_size);
            if (errno == EINTR) continue;
            throw_bad_input(name, std::string("read error: ") + std::strerror(errno));
        }
        bytes.resize(old_size + static_cast<std::size_t>(got));
        if (got == 0) break;
        if (bytes.size() > max_bytes) {
            throw_bad_input(name, "larger than the " + size_text(max_bytes) + " an input may have");
        }
        if (text && std::memchr(bytes.data() + old_size, 0, static_cast<std::size_t>(got))) break;
    }
    return bytes;
}

}  // namespace

std::string read_file(const fs::path& path, std::uint64_t max_bytes) {
    return read_input(path, max_bytes, /*text=*/false);
}

std::string read_text_file(const fs::path& path) {
    return read_input(path, kMaxInputBytes, /*text=*/true);
}

// Temporaries removed on a signal ----------------------------------------------
//
// The handler may run on any thread at any moment, so it touches only this
// fixed table: each slot's state is a lock-free atomic, and its path a C
// string built before the slot is published. The handler claims a live slot
// (kLive -> kClaimed) before it unlinks the path, so that a writer releasing
// the slot at that moment (kLive -> kFree) cannot free the string under it;
// a claimed slot is never reused, as the process is about to end.

namespace {

constexpr std::size_t kMaxLiveTemporaries = 64;
constexpr std::size_t kNoSlot = kMaxLiveTemporaries;
enum SlotState : int { kFree, kBusy, kLive, kClaimed };

struct TemporarySlot {
    std::atomic<int> state{kFree};
    char* path = nullptr;
};
static_assert(std::atomic<int>::is_always_lock_free);

TemporarySlot g_temporaries[kMaxLiveTemporaries];

constexpr int kCleanupSignals[] = {SIGHUP, SIGINT, SIGTERM, SIGPIPE};

extern "C" void remove_temporaries_and_reraise(int signal) {
    for (TemporarySlot& slot : g_temporaries) {
        int live = kLive;
        if (slot.state.compare_exchange_strong(live, kClaimed)) ::unlink(slot.path);
    }
    // SA_RESETHAND put back the default action; the signal is delivered again
    // once this handler returns (it is blocked in here), and ends the process
    // with the signal's status.
    ::raise(signal);
}

void install_signal_cleanup() {
    static std::once_flag once;
    std::call_once(once, [] {
        for (const int signal : kCleanupSignals) {
            struct sigaction old {};
            // Ignored (nohup) or handled by someone else: left alone.
            if (::sigaction(signal, nullptr, &old) != 0) continue;
            if ((old.sa_flags & SA_SIGINFO) != 0 || old.sa_handler != SIG_DFL) continue;
            struct sigaction action {};
            action.sa_handler = remove_temporaries_and_reraise;
            // A second stop signal waits for the first one's cleanup.
            sigemptyset(&action.sa_mask);
            for (const int other : kCleanupSignals) sigaddset(&action.sa_mask, other);
            action.sa_flags = SA_RESETHAND;
            ::sigaction(signal, &action, nullptr);
        }
    });
}

// A slot for `tmp`, or kNoSlot when all are taken (that temporary is then not
// removed on a signal; a run has a handful of outputs).
std::size_t register_temporary(const fs::path& tmp) {
    install_signal_cleanup();
    for (std::size_t k = 0; k < kMaxLiveTemporaries; ++k) {
        int expected = kFree;
        TemporarySlot& slot = g_temporaries[k];
        if (!slot.state.compare_exchange_strong(expected, kBusy)) continue;
        slot.path = ::strdup(tmp.c_str());
        if (slot.path == nullptr) {
            slot.state.store(kFree);
            throw std::bad_alloc();
        }
        slot.state.store(kLive);
        return k;
    }
    return kNoSlot;
}

void unregister_temporary(std::size_t k) {
    if (k == kNoSlot) return;
    TemporarySlot& slot = g_temporaries[k];
    int expected = kLive;
    if (!slot.state.compare_exchange_strong(expected, kBusy)) return;  // claimed: ending
    std::free(slot.path);
    slot.path = nullptr;
    slot.state.store(kFree);
}

}  // namespace

// Outputs ----------------------------------------------------------------------

namespace {

// Where an output's bytes go.
struct OutputTarget {
    fs::path target;      // `path` with its symbolic links followed
    bool direct = false;  // an existing non-regular file: written in place
};

// `path` with every symbolic link followed, also one that points where
// nothing is yet, made absolute and free of "." and "..".
fs::path resolve_name(const fs::path& path) {
    std::error_code ec;
    if (fs::exists(path, ec)) {
        fs::path canonical = fs::canonical(path, ec);
        if (!ec) return canonical;
    }
    fs::path p = path;
    for (int hops = 0; hops < 40; ++hops) {
        if (!fs::is_symlink(fs::symlink_status(p, ec))) break;
        const fs::path link = fs::read_symlink(p, ec);
        if (ec) break;
        p = link.is_absolute() ? link : p.parent_path() / link;
    }
    const fs::path absolute = fs::absolute(p, ec);
    if (ec) return p.lexically_normal();
    fs::path resolved = fs::weakly_canonical(absolute, ec);
    if (ec) return absolute.lexically_normal();
    return resolved;
}

OutputTarget resolve_output(const fs::path& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
        // Opened by its own name: /dev/stdout and /proc/self/fd/N lead to
        // pipes that have no name to resolve to.
        if (!S_ISREG(st.st_mode)) return {path, true};
    } else if (errno != ENOENT) {
        throw_io(path, "cannot write", errno);
    }
    return {resolve_name(path), false};
}

// A name that no other writer in this or another process picks, in the
// same folder (so that the rename is atomic) and short (a name of its own,
// not the file's plus a suffix, which a file name near the length limit
// would push past it).
fs::path temporary_name(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    return target.parent_path() /
           (".rc5d-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tmp");
}

void write_all(int fd, std::span<const std::byte> bytes, const fs::path& path) {
    const auto* data = reinterpret_cast<const char*>(bytes.data());
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t written = ::write(fd, data, left);
        if (written < 0) {
            if (errno == EINTR) continue;
            throw_io(path, "cannot write", errno);
        }
        data += written;
        left -= static_cast<std::size_t>(written);
    }
}

struct Temporary {
    fs::path name;  // empty: none (the output is written in place)
    std::size_t slot = kNoSlot;

    void remove() {
        if (name.empty()) return;
        ::unlink(name.c_str());
        unregister_temporary(slot);
        name.clear();
    }
    // Renamed into place: no longer ours to remove.
    void release() {
        unregister_temporary(slot);
        name.clear();
    }
};

// Writes `bytes` to a new temporary file beside `target`, flushed to disk;
// throws, leaving no temporary, when it cannot.
Temporary write_temporary(const fs::path& path, const fs::path& target,
                          std::span<const std::byte> bytes) {
    Temporary tmp;
    const fs::path name = temporary_name(target);
    // Registered before it exists, so that no moment has it on disk and
    // unknown to the signal handler.
    tmp.slot = register_temporary(name);
    Fd fd(::open(name.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644));
    if (fd.get() < 0) {
        const int error = errno;
        unregister_temporary(tmp.slot);
        throw_io(path, "cannot create", error);
    }
    tmp.name = name;
    try {
        write_all(fd.get(), bytes, path);
        // On disk before the rename, so that a crash leaves the old file or
        // the whole new one.
        if (::fsync(fd.get()) != 0 && errno != EINVAL) throw_io(path, "cannot write", errno);
        if (fd.close() != 0) throw_io(path, "cannot write", errno);
    } catch (...) {
        tmp.remove();
        throw;
    }
    return tmp;
}

void write_in_place(const fs::path& path, std::span<const std::byte> bytes) {
    Fd fd(::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY));
    if (fd.get() < 0) throw_io(path, "cannot open", errno);
    write_all(fd.get(), bytes, path);
    if (fd.close() != 0) throw_io(path, "cannot write", errno);
}

}  // namespace

void write_files_atomic(std::span<const OutputFile> files) {
    std::vector<OutputTarget> targets;
    targets.reserve(files.size());
    for (const OutputFile& f : files) targets.push_back(resolve_output(f.path));
    std::vector<Temporary> temporaries(files.size());
    const auto remove_temporaries = [&] {
        for (Temporary& t : temporaries) t.remove();
    };
    try {
        for (std::size_t k = 0; k < files.size(); ++k) {
            if (!targets[k].direct) {
                temporaries[k] = write_temporary(files[k].path, targets[k].target, files[k].bytes);
            }
        }
        // Once every temporary is complete: a device or FIFO that fails (a
        // full /dev/full) still leaves the regular outputs as they were.
        for (std::size_t k = 0; k < files.size(); ++k) {
            if (targets[k].direct) write_in_place(files[k].path, files[k].bytes);
        }
    } catch (...) {
        remove_temporaries();
        throw;
    }
    for (std::size_t k = 0; k < files.size(); ++k) {
        if (temporaries[k].name.empty()) continue;
        if (::rename(temporaries[k].name.c_str(), targets[k].target.c_str()) != 0) {
            const int error = errno;
            // Those before are in place; the rest go.
            remove_temporaries();
            throw_io(files[k].path, "cannot write", error);
        }
        temporaries[k].release();
    }
}

void write_file_atomic(const fs::path& path, std::span<const std::byte> bytes) {
    const OutputFile file{path, bytes};
    write_files_atomic({&file, 1});
}

void write_file_atomic(const fs::path& path, std::string_view text) {
    write_file_atomic(path, std::as_bytes(std::span(text.data(), text.size())));
}

namespace {

// The folder of `file` exists, is a folder, and takes a name that long.
void check_place(const std::string& name, const fs::path& file) {
    std::error_code ec;
    const fs::path parent = file.has_parent_path() ? file.parent_path() : fs::path(".");
    if (!fs::exists(parent, ec)) {
        throw_bad_input(name, "folder '" + parent.string() + "' does not exist");
    }
    if (!fs::is_directory(parent, ec)) {
        throw_bad_input(name, "'" + parent.string() + "' is not a folder");
    }
    const long name_max = ::pathconf(parent.c_str(), _PC_NAME_MAX);
    const std::size_t length = file.filename().string().size();
    if (name_max > 0 && length > static_cast<std::size_t>(name_max)) {
        throw_bad_input(name, "the file name is " + std::to_string(length) +
                                  " bytes long, more than the " + std::to_string(name_max) +
                                  " its folder allows");
    }
}

}  // namespace

void check_output_path(const fs::path& path) {
    const std::string name = path.string();
    if (name.empty()) throw_bad_input("''", "an empty output file name");
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw_bad_input(name, "is a directory, not a file name");
    check_place(name, path);
    const OutputTarget output = resolve_output(path);
    // Through a link: where the bytes go must take a file too.
    if (!output.direct) check_place(name, output.target);
}

bool same_file(const fs::path& a, const fs::path& b) {
    struct stat sa {
    }, sb{};
    const bool a_exists = ::stat(a.c_str(), &sa) == 0;
    const bool b_exists = ::stat(b.c_str(), &sb) == 0;
    if (a_exists && b_exists) return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    if (a_exists != b_exists) return false;
    return resolve_name(a) == resolve_name(b);
}

void check_distinct_files(std::span<const NamedPath> outputs, std::span<const NamedPath> inputs) {
    for (std::size_t k = 0; k < outputs.size(); ++k) {
        const NamedPath& out = outputs[k];
        if (out.path.empty()) continue;
        for (const NamedPath& in : inputs) {
            if (!in.path.empty() && same_file(out.path, in.path)) {
                throw_bad_input(out.what, out.path.string() + " would overwrite " + in.what + " " +
                                              in.path.string());
            }
        }
        for (std::size_t j = 0; j < k; ++j) {
            const NamedPath& earlier = outputs[j];
            if (!earlier.path.empty() && same_file(out.path, earlier.path)) {
                throw_bad_input(out.what, out.path.string() + " is the same file as " +
                                              earlier.what + " " + earlier.path.string());
            }
        }
    }
}

}  // namespace rc5d
