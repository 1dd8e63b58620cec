// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// File I/O that never leaves half a file (outputs go to a temporary name and are renamed), reads
// only regular files, and never lets an output overwrite an input.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <sphocc/core/error.h>

namespace sphocc {

// An open file descriptor that closes itself.
class FileDescriptor {
  public:
    FileDescriptor() = default;
    explicit FileDescriptor(int fd) : fd_(fd) {}
    FileDescriptor(FileDescriptor&& o) noexcept : fd_(o.Release()) {}
    FileDescriptor& operator=(FileDescriptor&& o) noexcept;
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    ~FileDescriptor();
    int Get() const { return fd_; }
    int Release() {
        int fd = fd_;
        fd_ = -1;
        return fd;
    }

  private:
    int fd_ = -1;
};

// Opens `file` for reading if it is a regular file. A FIFO, device or socket is refused without
// reading from it (it is opened with O_NONBLOCK, so a FIFO cannot block the check, and the kind is
// checked with fstat on the opened descriptor, so nothing can swap the file between check and
// open). Errors name the file: "no such file", "is a directory, not a <kind>", "is a FIFO, not a
// regular file", "cannot open: <reason>". `size` (optional) receives the file's size.
Result<FileDescriptor> OpenRegularFile(const std::filesystem::path& file, const char* kind = "file",
                                       uint64_t* size = nullptr);

// Reads from `fd` into out[0, n) until n bytes or the end of the file (retrying EINTR); returns
// the bytes read. Error: "read error", naming `where`.
Result<size_t> ReadUpTo(const FileDescriptor& fd, char* out, size_t n, const std::string& where);

// Whole file as bytes, through OpenRegularFile; also "file is N bytes, more than the L-byte limit".
// Never reads more than maxBytes + 1 bytes.
Result<std::string> ReadFile(const std::filesystem::path& file, size_t maxBytes = size_t(1) << 31);

// Writes `bytes` to `file` atomically: a temporary file beside it, then rename. Only a regular file
// (or nothing) is replaced, with its permission bits kept; a symlink is followed to its target,
// which is replaced (the temporary goes beside the target, the link stays); a directory, FIFO,
// device or socket is refused (see ResolveOutputPath).
Status WriteFileAtomic(const std::filesystem::path& file, std::string_view bytes);

// For writers that need a path (OpenEXR, libpng): `write` writes to the temporary path it is
// given (an empty file created for it); on success that file is renamed to `file`, on failure it
// is removed.
Status WriteFileAtomicWith(const std::filesystem::path& file,
                           const std::function<Status(const std::filesystem::path& tmp)>& write);

// The file an output named `file` replaces: `file` itself, or for a symlink (or a chain of them)
// its final target, which may not exist yet. Errors (naming `file`): a directory, or anything that
// exists and is not a regular file (a FIFO, character or block device, socket).
Result<std::filesystem::path> ResolveOutputPath(const std::filesystem::path& file);

// Checks before long work that `file` could be written: ResolveOutputPath's checks, and the
// target's directory exists and is writable.
Status CheckWritable(const std::filesystem::path& file);

// A path a command reads or writes, with the name its messages give it ("-o", "the scene").
struct RolePath {
    std::string role;
    std::filesystem::path path;
};

// Refuses, before any work, an output that is the same file as an input or as another output:
// the same device and inode where the file exists (hard links, symlinks, "./a" and "a"), or else
// the same path once symlinks, "." and ".." are resolved. Empty paths are skipped. The error names
// both paths: "<output>: <role> is the same file as <role> '<path>'".
Status CheckDistinctPaths(const std::vector<RolePath>& inputs,
                          const std::vector<RolePath>& outputs);

// All-or-nothing outputs of one command. Each Add writes one or more outputs to their temporaries
// (beside each target, as WriteFileAtomic does, with the same checks) and keeps them there;
// Commit renames them all into place at the end, after checking every target again. Until then
// no output is touched: a failed Add, a destroyed or discarded stage, a failed Commit and a
// terminating signal (the temporaries stay registered with InstallInterruptCleanup's handler)
// remove every temporary and leave every output as it was. A rename that fails inside Commit
// undoes the renames before it (old files come back from hard links made just before).
// Not thread-safe: one stage, used from one thread.
class StagedOutputs {
  public:
    StagedOutputs() = default;
    StagedOutputs(const StagedOutputs&) = delete;
    StagedOutputs& operator=(const StagedOutputs&) = delete;
    ~StagedOutputs();  // Discard()

    // Runs `write`; every WriteFileAtomic / WriteFileAtomicWith it calls on this thread (through
    // any writer, such as WriteImage or WriteSphereSet) is staged instead of renamed.
    Status Add(const std::function<Status()>& write);
    // Stages `bytes` for `file`.
    Status Add(const std::filesystem::path& file, std::string_view bytes);
    // Renames every staged temporary over its target; on failure nothing is replaced.
    Status Commit();
    // Removes every staged temporary.
    void Discard();

  private:
    friend struct StageAccess;
    struct Staged {
        std::string tmp;
        std::filesystem::path target;
        std::string where;  // the output as named, for messages
        int slot = -1;      // its entry in the signal handler's table
    };
    std::vector<Staged> staged_;
};

// Installs the handler that removes the temporary files in flight and then dies by the signal,
// for every terminating signal a process may catch (SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGALRM,
// SIGUSR1, SIGUSR2, SIGPIPE, SIGXCPU, SIGVTALRM, SIGPROF; one already ignored at start-up stays
// ignored), and ignores SIGXFSZ so that a file-size limit is a write error (EFBIG). The CLI calls
// it once at start-up.
void InstallInterruptCleanup();

}  // namespace sphocc
