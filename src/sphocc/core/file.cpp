// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Atomic output files and checked input files.
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <signal.h>
#include <sstream>
#include <unistd.h>

#include <sphocc/core/file.h>

namespace sphocc {
namespace fs = std::filesystem;
namespace {

// Paths of temporary files in flight, kept in a fixed array so the signal handler can read them
// without allocating.
constexpr int kMaxTemps = 64;
char gTemps[kMaxTemps][4096];
std::atomic<bool> gTempUsed[kMaxTemps];
std::mutex gTempMutex;

int RegisterTemp(const std::string& path) {
    std::lock_guard<std::mutex> lock(gTempMutex);
    for (int i = 0; i < kMaxTemps; ++i) {
        if (!gTempUsed[i].load()) {
            std::strncpy(gTemps[i], path.c_str(), sizeof(gTemps[i]) - 1);
            gTemps[i][sizeof(gTemps[i]) - 1] = 0;
            gTempUsed[i].store(true);
            return i;
        }
    }
    return -1;
}

void UnregisterTemp(int slot) {
    if (slot >= 0) gTempUsed[slot].store(false);
}

extern "C" void OnInterrupt(int sig) {
    for (int i = 0; i < kMaxTemps; ++i) {
        if (gTempUsed[i].load()) unlink(gTemps[i]);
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

}  // namespace

void InstallInterruptCleanup() {
    struct sigaction sa {};
    sa.sa_handler = OnInterrupt;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
}

Result<std::string> ReadFile(const fs::path& file, size_t maxBytes) {
    std::error_code ec;
    if (!fs::exists(file, ec)) return MakeError(file.string(), "no such file");
    if (fs::is_directory(file, ec)) return MakeError(file.string(), "is a directory, not a file");
    std::ifstream in(file, std::ios::binary);
    if (!in) return MakeError(file.string(), std::string("cannot open: ") + std::strerror(errno));
    auto tooLarge = [&](uintmax_t bytes) {
        return MakeError(file.string(), "file is " + std::to_string(bytes) +
                                            " bytes, more than the " + std::to_string(maxBytes) +
                                            "-byte limit");
    };
    auto size = fs::file_size(file, ec);
    if (!ec && size > maxBytes) return tooLarge(size);
    std::string text;
    if (!ec) {
        // One read into a string of the file's size (a stream copy reallocates and copies).
        text.resize(size_t(size));
        in.read(text.data(), std::streamsize(size));
        if (in.bad()) return MakeError(file.string(), "read error");
        text.resize(size_t(in.gcount()));  // shorter if the file shrank meanwhile
        if (in.peek() == std::ifstream::traits_type::eof()) return text;
    }
    // Unknown size (not a regular file) or more bytes than it had: the rest by the stream.
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) return MakeError(file.string(), "read error");
    text += ss.str();
    if (text.size() > maxBytes) return tooLarge(text.size());
    return text;
}

Status CheckWritable(const fs::path& file) {
    std::error_code ec;
    fs::path dir = file.parent_path();
    if (dir.empty()) dir = ".";
    if (file.filename().empty()) return MakeError(file.string(), "output path names no file");
    if (!fs::is_directory(dir, ec)) {
        return MakeError(file.string(),
                         "cannot write: directory '" + dir.string() + "' does not exist");
    }
    if (fs::is_directory(file, ec)) return MakeError(file.string(), "cannot write: is a directory");
    if (access(dir.c_str(), W_OK) != 0) {
        return MakeError(file.string(),
                         "cannot write: directory '" + dir.string() + "' is not writable");
    }
    return {};
}

Status WriteFileAtomicWith(const fs::path& file,
                           const std::function<Status(const fs::path& tmp)>& write) {
    SPHOCC_TRY_STATUS(CheckWritable(file));
    std::string tmp = TempName(file);
    int slot = RegisterTemp(tmp);
    Status st = write(tmp);
    std::error_code ec;
    if (st) {
        fs::rename(tmp, file, ec);
        if (ec) st = MakeError(file.string(), "cannot write: " + ec.message());
    }
    if (!st) fs::remove(tmp, ec);
    UnregisterTemp(slot);
    return st;
}

Status WriteFileAtomic(const fs::path& file, std::string_view bytes) {
    return WriteFileAtomicWith(file, [&](const fs::path& tmp) -> Status {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            return MakeError(file.string(), std::string("cannot write: ") + std::strerror(errno));
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.flush();
        if (!out) return MakeError(file.string(), "write failed (disk full?)");
        return {};
    });
}

}  // namespace sphocc
