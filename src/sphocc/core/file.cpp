// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Atomic output files and checked input files.
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <mutex>
#include <signal.h>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include <sphocc/core/file.h>

namespace sphocc {
namespace fs = std::filesystem;

// WriteAtomic's way into a StagedOutputs.
struct StageAccess {
    static void Hold(StagedOutputs& stage, StagedOutputs::Staged staged) {
        stage.staged_.push_back(std::move(staged));
    }
};

namespace {

// Paths of temporary files in flight (each written by WriteAtomic, or staged until a
// StagedOutputs commits it, and the backups a commit keeps), in a fixed table of pointers so the
// signal handler can read them without allocating or locking.
constexpr int kMaxTemps = 4096;
std::atomic<char*> gTemps[kMaxTemps];
std::mutex gTempMutex;

int RegisterTemp(const std::string& path) {
    std::lock_guard<std::mutex> lock(gTempMutex);
    for (int i = 0; i < kMaxTemps; ++i) {
        if (gTemps[i].load() == nullptr) {
            gTemps[i].store(strdup(path.c_str()));
            return i;
        }
    }
    return -1;
}

void UnregisterTemp(int slot) {
    if (slot < 0) return;
    std::lock_guard<std::mutex> lock(gTempMutex);
    std::free(gTemps[slot].exchange(nullptr));
}

// The StagedOutputs whose Add is running on this thread: WriteAtomic hands it the written
// temporary instead of renaming it.
thread_local StagedOutputs* tStage = nullptr;

extern "C" void OnInterrupt(int sig) {
    for (int i = 0; i < kMaxTemps; ++i) {
        if (const char* tmp = gTemps[i].load()) unlink(tmp);
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

std::string TempName(const fs::path& file) {
    static std::atomic<unsigned> counter{0};
    std::ostringstream s;
    s << file.string() << ".tmp-" << getpid() << "-" << counter++;
    return s.str();
}

// "a FIFO", "a character device", ...: what a path names that is neither a file nor a folder.
std::string KindOf(mode_t mode) {
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    if (S_ISLNK(mode)) return "a symbolic link";
    return "a special file";
}

Status CheckInputKind(const struct stat& st, const std::string& where, const char* kind) {
    if (S_ISDIR(st.st_mode)) return MakeError(where, std::string("is a directory, not a ") + kind);
    if (!S_ISREG(st.st_mode))
        return MakeError(where, "is " + KindOf(st.st_mode) + ", not a regular file");
    return {};
}

Error OpenError(const std::string& where, int err) {
    if (err == ENOENT || err == ENOTDIR) return MakeError(where, "no such file");
    return MakeError(where, std::string("cannot open: ") + std::strerror(err));
}

// What an output may replace: nothing, or a regular file.
Status CheckReplaceable(const fs::path& target, const std::string& where) {
    struct stat st;
    if (lstat(target.c_str(), &st) != 0) return {};  // nothing there yet
    if (S_ISDIR(st.st_mode)) return MakeError(where, "cannot write: is a directory");
    if (!S_ISREG(st.st_mode)) {
        return MakeError(where, "cannot write: is " + KindOf(st.st_mode) +
                                    ", not a regular file (outputs replace only regular files)");
    }
    return {};
}

// write(2) all of `bytes`, retrying after signals and short writes.
bool WriteAll(int fd, std::string_view bytes) {
    while (!bytes.empty()) {
        ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        bytes.remove_prefix(size_t(n));
    }
    return true;
}

// The temporary beside `target` (created empty and exclusively, so nothing already at that name is
// followed or overwritten), then `write`, the old file's permission bits, and the rename.
Status WriteAtomic(const fs::path& file,
                   const std::function<Status(int fd, const fs::path& tmp)>& write) {
    SPHOCC_TRY_STATUS(CheckWritable(file));
    SPHOCC_TRY(fs::path target, ResolveOutputPath(file));
    const std::string where = file.string();
    struct stat old;
    const bool replacing = stat(target.c_str(), &old) == 0;
    std::string tmp;
    int slot = -1;
    FileDescriptor fd;
    for (int attempt = 0; attempt < 100 && fd.Get() < 0; ++attempt) {
        tmp = TempName(target);
        slot = RegisterTemp(tmp);
        fd = FileDescriptor(open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666));
        if (fd.Get() < 0) {
            const int err = errno;
            UnregisterTemp(slot);
            slot = -1;
            if (err != EEXIST)
                return MakeError(where, std::string("cannot write: ") + std::strerror(err));
        }
    }
    if (fd.Get() < 0) return MakeError(where, "cannot write: no free temporary name");
    Status st = write(fd.Get(), tmp);
    if (close(fd.Release()) != 0 && st) {
        st = MakeError(where, std::string("cannot write: ") + std::strerror(errno));
    }
    if (st && replacing) {
        if (chmod(tmp.c_str(), old.st_mode & 07777) != 0) {
            st = MakeError(where, std::string("cannot write: ") + std::strerror(errno));
        } else if (old.st_uid != geteuid() || old.st_gid != getegid()) {
            // Keep the owner where allowed (root, or a group the user is in); else the user's.
            if (chown(tmp.c_str(), old.st_uid, old.st_gid) != 0)
                (void)!chown(tmp.c_str(), -1, old.st_gid);
        }
    }
    if (st && tStage) {
        // Staged: the temporary stays (registered, so a signal still removes it) until the
        // stage commits or discards it.
        if (slot < 0) {
            st = MakeError(where, "cannot write: more than " + std::to_string(kMaxTemps) +
                                      " temporary files at once");
        } else {
            StageAccess::Hold(*tStage, {tmp, target, where, slot});
            return {};
        }
    }
    // The target may have changed since the first check: the rename still replaces only a file.
    if (st) st = CheckReplaceable(target, where);
    if (st && rename(tmp.c_str(), target.c_str()) != 0) {
        st = MakeError(where, std::string("cannot write: ") + std::strerror(errno));
    }
    if (!st) unlink(tmp.c_str());
    UnregisterTemp(slot);
    return st;
}

struct Identity {
    bool exists = false;
    dev_t dev = 0;
    ino_t ino = 0;
    fs::path resolved;
};

Identity Identify(const fs::path& path, bool output) {
    Identity id;
    fs::path target = path;
    if (output) {
        if (Result<fs::path> r = ResolveOutputPath(path)) target = *r;
    }
    struct stat st;
    if (stat(target.c_str(), &st) == 0) {
        id.exists = true;
        id.dev = st.st_dev;
        id.ino = st.st_ino;
    }
    std::error_code ec;
    id.resolved = fs::weakly_canonical(fs::absolute(target, ec), ec);
    if (ec) id.resolved = fs::absolute(target, ec).lexically_normal();
    return id;
}

bool SameFile(const Identity& a, const Identity& b) {
    if (a.exists && b.exists) return a.dev == b.dev && a.ino == b.ino;
    return a.resolved == b.resolved;
}

}  // namespace

FileDescriptor& FileDescriptor::operator=(FileDescriptor&& o) noexcept {
    if (this != &o) {
        if (fd_ >= 0) close(fd_);
        fd_ = o.Release();
    }
    return *this;
}

FileDescriptor::~FileDescriptor() {
    if (fd_ >= 0) close(fd_);
}

void InstallInterruptCleanup() {
    // Every signal whose default action ends the process and that a process may catch; the
    // program-error signals (SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT) are left to their default.
    static constexpr int kTerminating[] = {SIGHUP,  SIGINT,  SIGQUIT, SIGTERM,   SIGALRM, SIGUSR1,
                                           SIGUSR2, SIGPIPE, SIGXCPU, SIGVTALRM, SIGPROF};
    struct sigaction sa {};
    sa.sa_handler = OnInterrupt;
    sigemptyset(&sa.sa_mask);
    for (int sig : kTerminating) sigaddset(&sa.sa_mask, sig);  // one cleanup at a time
    for (int sig : kTerminating) {
        struct sigaction old {};
        sigaction(sig, nullptr, &old);
        if (old.sa_handler == SIG_IGN) continue;  // ignored by whoever started us (nohup, ...)
        sigaction(sig, &sa, nullptr);
    }
    // A file-size limit (ulimit -f) makes write(2) fail with EFBIG, an ordinary write error,
    // instead of killing the process in the middle of a write.
    signal(SIGXFSZ, SIG_IGN);
}

Result<FileDescriptor> OpenRegularFile(const fs::path& file, const char* kind, uint64_t* size) {
    const std::string where = file.string();
    struct stat st;
    // A device is refused before it is opened (opening some has effects of its own) ...
    if (stat(file.c_str(), &st) != 0) return OpenError(where, errno);
    SPHOCC_TRY_STATUS(CheckInputKind(st, where, kind));
    // ... and what was opened is checked again: O_NONBLOCK keeps a FIFO swapped in meanwhile from
    // blocking the open, fstat sees the file actually opened.
    FileDescriptor fd(open(file.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC));
    if (fd.Get() < 0) return OpenError(where, errno);
    if (fstat(fd.Get(), &st) != 0) {
        return MakeError(where, std::string("cannot open: ") + std::strerror(errno));
    }
    SPHOCC_TRY_STATUS(CheckInputKind(st, where, kind));
    const int flags = fcntl(fd.Get(), F_GETFL);
    if (flags >= 0) fcntl(fd.Get(), F_SETFL, flags & ~O_NONBLOCK);
    if (size) *size = uint64_t(st.st_size);
    return fd;
}

Result<size_t> ReadUpTo(const FileDescriptor& fd, char* out, size_t n, const std::string& where) {
    size_t got = 0;
    while (got < n) {
        const ssize_t r = read(fd.Get(), out + got, n - got);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) return MakeError(where, "read error");
        if (r == 0) break;
        got += size_t(r);
    }
    return got;
}

Result<std::string> ReadFile(const fs::path& file, size_t maxBytes) {
    const std::string where = file.string();
    auto tooLarge = [&](uintmax_t bytes) {
        return MakeError(where, "file is " + std::to_string(bytes) + " bytes, more than the " +
                                    std::to_string(maxBytes) + "-byte limit");
    };
    uint64_t size = 0;
    SPHOCC_TRY(FileDescriptor fd, OpenRegularFile(file, "file", &size));
    if (size > maxBytes) return tooLarge(size);
    // One read into a string of the file's size; then, if bytes remain (a file that grew, or
    // one that reports no size), reads in chunks, never past the limit.
    std::string text(size_t(size), '\0');
    SPHOCC_TRY(size_t got, ReadUpTo(fd, text.data(), text.size(), where));
    text.resize(got);  // shorter if the file shrank meanwhile
    char chunk[65536];
    for (;;) {
        ssize_t n = read(fd.Get(), chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return MakeError(where, "read error");
        if (n == 0) return text;
        if (text.size() + size_t(n) > maxBytes) return tooLarge(text.size() + size_t(n));
        text.append(chunk, size_t(n));
    }
}

Result<fs::path> ResolveOutputPath(const fs::path& file) {
    const std::string where = file.string();
    fs::path p = file;
    for (int hops = 0;; ++hops) {
        struct stat st;
        if (lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) break;
        if (hops == 40) return MakeError(where, "cannot write: too many levels of symbolic links");
        std::error_code ec;
        fs::path target = fs::read_symlink(p, ec);
        if (ec) return MakeError(where, "cannot write: " + ec.message());
        p = target.is_absolute() ? target : p.parent_path() / target;
    }
    SPHOCC_TRY_STATUS(CheckReplaceable(p, where));
    return p;
}

Status CheckWritable(const fs::path& file) {
    std::error_code ec;
    if (file.filename().empty()) return MakeError(file.string(), "output path names no file");
    fs::path dir = file.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec)) {
        return MakeError(file.string(),
                         "cannot write: directory '" + dir.string() + "' does not exist");
    }
    SPHOCC_TRY(fs::path target, ResolveOutputPath(file));
    dir = target.parent_path();
    if (dir.empty()) dir = ".";
    if (!fs::is_directory(dir, ec)) {
        return MakeError(file.string(),
                         "cannot write: directory '" + dir.string() + "' does not exist");
    }
    if (access(dir.c_str(), W_OK) != 0) {
        return MakeError(file.string(),
                         "cannot write: directory '" + dir.string() + "' is not writable");
    }
    return {};
}

Status WriteFileAtomicWith(const fs::path& file,
                           const std::function<Status(const fs::path& tmp)>& write) {
    return WriteAtomic(file, [&](int, const fs::path& tmp) { return write(tmp); });
}

Status WriteFileAtomic(const fs::path& file, std::string_view bytes) {
    return WriteAtomic(file, [&](int fd, const fs::path&) -> Status {
        errno = 0;
        if (!WriteAll(fd, bytes)) {
            const int err = errno;
            return MakeError(file.string(), std::string("cannot write: ") +
                                                (err ? std::strerror(err) : "short write"));
        }
        return {};
    });
}

Status CheckDistinctPaths(const std::vector<RolePath>& inputs,
                          const std::vector<RolePath>& outputs) {
    std::vector<Identity> in, out;
    for (const RolePath& p : inputs)
        in.push_back(p.path.empty() ? Identity{} : Identify(p.path, false));
    for (const RolePath& p : outputs)
        out.push_back(p.path.empty() ? Identity{} : Identify(p.path, true));
    for (size_t o = 0; o < outputs.size(); ++o) {
        if (outputs[o].path.empty()) continue;
        for (size_t i = 0; i < inputs.size(); ++i) {
            if (inputs[i].path.empty() || !SameFile(out[o], in[i])) continue;
            return MakeError(outputs[o].path.string(),
                             outputs[o].role + " is the same file as " + inputs[i].role + " '" +
                                 inputs[i].path.string() +
                                 "' (an output may not overwrite an input)");
        }
        for (size_t k = 0; k < o; ++k) {
            if (outputs[k].path.empty() || !SameFile(out[o], out[k])) continue;
            return MakeError(outputs[o].path.string(),
                             outputs[o].role + " is the same file as " + outputs[k].role + " '" +
                                 outputs[k].path.string() + "' (two outputs may not be one file)");
        }
    }
    return {};
}

StagedOutputs::~StagedOutputs() { Discard(); }

Status StagedOutputs::Add(const std::function<Status()>& write) {
    StagedOutputs* outer = tStage;
    tStage = this;
    Status st = write();
    tStage = outer;
    return st;
}

Status StagedOutputs::Add(const fs::path& file, std::string_view bytes) {
    return Add([&] { return WriteFileAtomic(file, bytes); });
}

void StagedOutputs::Discard() {
    for (const Staged& s : staged_) {
        unlink(s.tmp.c_str());
        UnregisterTemp(s.slot);
    }
    staged_.clear();
}

Status StagedOutputs::Commit() {
    // Every target is checked again before anything is renamed: each may still be only a
    // regular file or nothing.
    for (const Staged& s : staged_) {
        if (Status st = CheckReplaceable(s.target, s.where); !st) {
            Discard();
            return st;
        }
    }
    // A hard link to each file about to be replaced, so that a failed rename can put the old
    // files back (a file system without hard links gets no backup: a failure there leaves the
    // earlier outputs new).
    struct Backup {
        std::string path;
        int slot = -1;
        bool existed = false;  // the target existed (with or without a backup)
    };
    std::vector<Backup> backups(staged_.size());
    auto dropBackups = [&] {
        for (Backup& b : backups) {
            if (b.path.empty()) continue;
            unlink(b.path.c_str());
            UnregisterTemp(b.slot);
        }
    };
    for (size_t i = 0; i < staged_.size(); ++i) {
        struct stat st;
        if (lstat(staged_[i].target.c_str(), &st) != 0) continue;
        backups[i].existed = true;
        for (int attempt = 0; attempt < 100; ++attempt) {
            std::string name = TempName(staged_[i].target);
            int slot = RegisterTemp(name);
            if (link(staged_[i].target.c_str(), name.c_str()) == 0) {
                backups[i] = {name, slot, true};
                break;
            }
            const int err = errno;
            UnregisterTemp(slot);
            if (err != EEXIST) break;
        }
    }
    for (size_t i = 0; i < staged_.size(); ++i) {
        if (rename(staged_[i].tmp.c_str(), staged_[i].target.c_str()) == 0) continue;
        Status st =
            MakeError(staged_[i].where, std::string("cannot write: ") + std::strerror(errno));
        // Undo the renames done: the old file back where there was one, else no file.
        for (size_t k = 0; k < i; ++k) {
            if (!backups[k].path.empty()) {
                if (rename(backups[k].path.c_str(), staged_[k].target.c_str()) == 0) {
                    UnregisterTemp(backups[k].slot);
                    backups[k] = {};
                }
            } else if (!backups[k].existed) {
                unlink(staged_[k].target.c_str());
            }
        }
        for (size_t k = 0; k < i; ++k) UnregisterTemp(staged_[k].slot);
        staged_.erase(staged_.begin(), staged_.begin() + std::ptrdiff_t(i));
        Discard();
        dropBackups();
        return st;
    }
    for (const Staged& s : staged_) UnregisterTemp(s.slot);
    staged_.clear();
    dropBackups();
    return {};
}

}  // namespace sphocc
