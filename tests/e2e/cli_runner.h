// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Runs the sphocc executable as a child process with a time limit and captures what it printed.
#pragma once

#include <chrono>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <signal.h>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace sphocc::test {

struct CliRun {
    int exitCode = -1;  // valid when !signaled && !timedOut
    bool signaled = false;
    int signal = 0;
    bool timedOut = false;
    double seconds = 0;
    std::string out, err;
};

inline std::string SlurpFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// Splits a command line written the way a POSIX shell reads it, for the subset the tests use:
// words separated by blanks, single-quoted parts taken literally, and outside quotes a backslash
// taking the next character literally (so 'it'\''s' is one word, it's).
inline std::vector<std::string> SplitCommandLine(const std::string& line) {
    std::vector<std::string> words;
    std::string word;
    bool inWord = false, quoted = false, escaped = false;
    for (char c : line) {
        if (escaped) {
            word += c;
            escaped = false;
        } else if (quoted) {
            if (c == '\'') {
                quoted = false;
            } else {
                word += c;
            }
        } else if (c == '\'') {
            quoted = inWord = true;
        } else if (c == '\\') {
            escaped = inWord = true;  // the next character, taken literally
        } else if (c == ' ' || c == '\t' || c == '\n') {
            if (inWord) words.push_back(word);
            word.clear();
            inWord = false;
        } else {
            word += c;
            inWord = true;
        }
    }
    if (inWord) words.push_back(word);
    return words;
}

// The factor every wall-clock limit of RunCli is multiplied by: the limits are written for an
// optimised build, and a sanitizer build runs several times slower (SPHOCC_TEST_TIMEOUT_SCALE,
// 4 when configured with SPHOCC_SANITIZE: tests/e2e/CMakeLists.txt). The environment variable
// SPHOCC_TEST_TIMEOUT_SCALE (a positive number) multiplies it again, for a slow or busy machine.
inline double TimeoutScale() {
#ifdef SPHOCC_TEST_TIMEOUT_SCALE
    double scale = SPHOCC_TEST_TIMEOUT_SCALE;
#else
    double scale = 1;
#endif
    if (const char* e = std::getenv("SPHOCC_TEST_TIMEOUT_SCALE"); e && *e) {
        char* end = nullptr;
        const double f = std::strtod(e, &end);
        if (*end == '\0' && f > 0 && f < 1000) scale *= f;
    }
    return scale;
}

// Starts `exe args...` with stdout and stderr redirected to files in `logDir`. If `onStarted` is
// given it is called with the child's pid (for tests that send signals). The child is killed
// (SIGKILL) after `timeoutS` x TimeoutScale() seconds and the run counts as timed out. `env` holds
// "NAME=value" entries set in the child on top of the inherited environment.
template <typename OnStarted>
CliRun RunCli(const std::string& exe, const std::vector<std::string>& args,
              const std::filesystem::path& logDir, double timeoutS, OnStarted onStarted,
              const std::vector<std::string>& env = {}) {
    namespace fs = std::filesystem;
    fs::create_directories(logDir);
    const fs::path outPath = logDir / "stdout.txt", errPath = logDir / "stderr.txt";
    std::vector<std::string> argvStore;
    argvStore.push_back(exe);
    argvStore.insert(argvStore.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argvStore) argv.push_back(a.data());
    argv.push_back(nullptr);

    timeoutS *= TimeoutScale();
    auto start = std::chrono::steady_clock::now();
    pid_t pid = fork();
    if (pid == 0) {
        int o = open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int e = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int in = open("/dev/null", O_RDONLY);
        if (o < 0 || e < 0 || in < 0) _exit(127);
        dup2(in, 0);
        dup2(o, 1);
        dup2(e, 2);
        // A fresh process group so that a kill reaches any helper threads' children too.
        setpgid(0, 0);
        for (const std::string& kv : env) {
            const size_t eq = kv.find('=');
            if (eq != std::string::npos) setenv(kv.substr(0, eq).c_str(), kv.c_str() + eq + 1, 1);
        }
        execv(exe.c_str(), argv.data());
        _exit(127);
    }
    CliRun r;
    if (pid < 0) return r;
    onStarted(pid);
    int status = 0;
    for (;;) {
        pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (t > timeoutS) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            r.timedOut = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!r.timedOut) {
        if (WIFSIGNALED(status)) {
            r.signaled = true;
            r.signal = WTERMSIG(status);
        } else if (WIFEXITED(status)) {
            r.exitCode = WEXITSTATUS(status);
        }
    }
    r.out = SlurpFile(outPath);
    r.err = SlurpFile(errPath);
    return r;
}

inline CliRun RunCli(const std::string& exe, const std::vector<std::string>& args,
                     const std::filesystem::path& logDir, double timeoutS = 20) {
    return RunCli(exe, args, logDir, timeoutS, [](pid_t) {});
}

// Whether the subcommand exists in this build: `sphocc <command> --help` exits 0 and prints that
// command's usage (without it, CLI11 prints the top-level help instead).
inline bool HasCommand(const std::string& exe, const std::string& command,
                       const std::filesystem::path& logDir) {
    CliRun r = RunCli(exe, {command, "--help"},
                      logDir / ("has_" + command + "-" + std::to_string(getpid())), 20);
    return !r.timedOut && !r.signaled && r.exitCode == 0 &&
           r.out.find("sphocc " + command) != std::string::npos;
}

// Files (recursively) under `dir`, as paths relative to it.
inline std::vector<std::string> FilesUnder(const std::filesystem::path& dir) {
    std::vector<std::string> files;
    std::error_code ec;
    if (!std::filesystem::exists(dir, ec)) return files;
    for (auto& e : std::filesystem::recursive_directory_iterator(dir, ec)) {
        files.push_back(std::filesystem::relative(e.path(), dir).string());
    }
    return files;
}

// While process `pid` runs, watches `dir` and sends `sig` the moment a file whose name contains
// ".tmp" (an output's temporary) and starts with `prefix` appears there. Returns whether the
// signal was sent; false when the process ended first (it is left unreaped for RunCli).
inline bool SignalWhenTemporaryAppears(pid_t pid, const std::filesystem::path& dir, int sig,
                                       const std::string& prefix = "") {
    for (;;) {
        for (const auto& f : FilesUnder(dir)) {
            if (f.find(".tmp") != std::string::npos && f.rfind(prefix, 0) == 0) {
                kill(pid, sig);
                return true;
            }
        }
        siginfo_t info{};
        if (waitid(P_PID, pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid) {
            return false;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
}

// A clean failure message: the last line is "sphocc: error: ...", and no other line is an error
// (warnings and informational lines about work done before the failure may precede it).
inline bool IsOneErrorLine(const std::string& err) {
    if (err.empty() || err.back() != '\n') return false;
    std::vector<std::string> lines;
    for (size_t p = 0, q; p < err.size(); p = q + 1) {
        q = err.find('\n', p);
        lines.push_back(err.substr(p, q - p));
    }
    if (lines.back().rfind("sphocc: error: ", 0) != 0) return false;
    for (size_t i = 0; i + 1 < lines.size(); ++i) {
        if (lines[i].find("error") != std::string::npos) return false;
    }
    return true;
}

inline std::string Describe(const CliRun& r) {
    std::ostringstream s;
    if (r.timedOut) {
        s << "timed out after " << r.seconds << " s";
    } else if (r.signaled) {
        s << "killed by signal " << r.signal << " (" << strsignal(r.signal) << ")";
    } else {
        s << "exit " << r.exitCode;
    }
    s << " in " << r.seconds << " s\n--- stderr ---\n" << r.err << "--- stdout ---\n" << r.out;
    return s.str();
}

// What a test checks of a finished run: the exit code (-1 after a time-out, 128 + N after signal
// N) and what it printed (after a time-out, err describes it).
struct CliResult {
    int code = -1;
    std::string out, err;
};

// Runs `exe` with the words of `args` (quoted as SplitCommandLine reads them) in `dir`, which
// also holds the sphere cache of built-in scenes (XDG_CACHE_HOME=dir/cache), with a time limit.
inline CliResult RunInFolder(const std::string& exe, const std::string& args,
                             const std::filesystem::path& dir, double timeoutS) {
    const CliRun run = RunCli(exe, SplitCommandLine(args), dir, timeoutS, [](pid_t) {},
                              {"XDG_CACHE_HOME=" + (dir / "cache").string()});
    CliResult r;
    r.code = run.timedOut ? -1 : (run.signaled ? 128 + run.signal : run.exitCode);
    r.out = run.out;
    r.err = run.timedOut ? Describe(run) : run.err;
    return r;
}

}  // namespace sphocc::test
