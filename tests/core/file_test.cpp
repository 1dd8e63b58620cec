// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
#include <chrono>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <string>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <sphocc/core/file.h>

#include "../skip_or_fail.h"

namespace sphocc {
namespace {

namespace fs = std::filesystem;

fs::path TempDir() {
    fs::path dir =
        fs::temp_directory_path() /
        ("sphocc-file-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

TEST(ReadFile, ReturnsTheBytesWritten) {
    const fs::path dir = TempDir();
    // Every byte value, NULs included, and sizes around the stream buffer's.
    for (size_t n : {size_t(0), size_t(1), size_t(255), size_t(4096), size_t(100003)}) {
        std::string bytes(n, '\0');
        for (size_t i = 0; i < n; ++i) bytes[i] = char((i * 131 + 7) & 0xff);
        std::string name = "f";
        name += std::to_string(n);  // (not "f" + ...: GCC 12 warns falsely, -Wrestrict)
        const fs::path file = dir / name;
        ASSERT_TRUE(WriteFileAtomic(file, bytes).ok());
        Result<std::string> back = ReadFile(file);
        ASSERT_TRUE(back.ok()) << back.error().Message();
        EXPECT_EQ(*back, bytes) << n;
    }
    fs::remove_all(dir);
}

TEST(ReadFile, ErrorsNameTheFile) {
    const fs::path dir = TempDir();
    Result<std::string> missing = ReadFile(dir / "missing.json");
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.error().Message().find("missing.json"), std::string::npos);
    EXPECT_NE(missing.error().Message().find("no such file"), std::string::npos);

    Result<std::string> directory = ReadFile(dir);
    ASSERT_FALSE(directory.ok());
    EXPECT_NE(directory.error().Message().find("is a directory"), std::string::npos);

    const fs::path big = dir / "big.bin";
    ASSERT_TRUE(WriteFileAtomic(big, std::string(1000, 'x')).ok());
    Result<std::string> tooBig = ReadFile(big, 999);
    ASSERT_FALSE(tooBig.ok());
    EXPECT_NE(tooBig.error().Message().find("999-byte limit"), std::string::npos);
    Result<std::string> fits = ReadFile(big, 1000);
    ASSERT_TRUE(fits.ok());
    EXPECT_EQ(fits->size(), 1000u);
    fs::remove_all(dir);
}

// Files of `dir` whose names hold ".tmp-" (temporaries left behind).
std::vector<std::string> Temporaries(const fs::path& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (e.path().filename().string().find(".tmp-") != std::string::npos) {
            found.push_back(e.path().string());
        }
    }
    return found;
}

mode_t ModeOf(const fs::path& p) {
    struct stat st {};
    EXPECT_EQ(lstat(p.c_str(), &st), 0) << p;
    return st.st_mode;
}

std::string Slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(ReadFile, RefusesSpecialFilesWithoutReadingThem) {
    const fs::path dir = TempDir();
    const fs::path fifo = dir / "scene.json";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    const auto start = std::chrono::steady_clock::now();
    // A FIFO with no writer: an ordinary open would block forever.
    Result<std::string> fromFifo = ReadFile(fifo);
    ASSERT_FALSE(fromFifo.ok());
    EXPECT_EQ(fromFifo.error().Message(), fifo.string() + ": is a FIFO, not a regular file");
    // Character devices that never end: refused before any byte is read.
    for (const char* device : {"/dev/zero", "/dev/urandom", "/dev/null"}) {
        Result<std::string> r = ReadFile(device);
        ASSERT_FALSE(r.ok()) << device;
        EXPECT_EQ(r.error().Message(),
                  std::string(device) + ": is a character device, not a regular file");
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5);
    Result<FileDescriptor> mesh = OpenRegularFile("/dev/zero", "mesh file");
    ASSERT_FALSE(mesh.ok());
    EXPECT_NE(mesh.error().Message().find("character device"), std::string::npos);
    Result<FileDescriptor> folder = OpenRegularFile(dir, "mesh file");
    ASSERT_FALSE(folder.ok());
    EXPECT_NE(folder.error().Message().find("is a directory, not a mesh file"), std::string::npos);
    // A symlink to a regular file is read through.
    ASSERT_TRUE(WriteFileAtomic(dir / "real.txt", "abc").ok());
    fs::create_symlink("real.txt", dir / "link.txt");
    Result<std::string> viaLink = ReadFile(dir / "link.txt");
    ASSERT_TRUE(viaLink.ok()) << viaLink.error().Message();
    EXPECT_EQ(*viaLink, "abc");
    fs::create_symlink("fifo-link-target", dir / "fifo-link");
    ASSERT_EQ(mkfifo((dir / "fifo-link-target").c_str(), 0600), 0);
    EXPECT_FALSE(ReadFile(dir / "fifo-link").ok());
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, KeepsTheModeOfAReplacedFile) {
    const fs::path dir = TempDir();
    const fs::path file = dir / "secret.json";
    ASSERT_TRUE(WriteFileAtomic(file, "old").ok());
    ASSERT_EQ(chmod(file.c_str(), 0600), 0);
    ASSERT_TRUE(WriteFileAtomic(file, "new").ok());
    EXPECT_EQ(Slurp(file), "new");
    EXPECT_EQ(ModeOf(file) & 07777, 0600u);
    ASSERT_EQ(chmod(file.c_str(), 0640), 0);
    ASSERT_TRUE(WriteFileAtomicWith(file, [](const fs::path& tmp) -> Status {
                    std::ofstream(tmp) << "by path";
                    return {};
                }).ok());
    EXPECT_EQ(Slurp(file), "by path");
    EXPECT_EQ(ModeOf(file) & 07777, 0640u);
    EXPECT_TRUE(Temporaries(dir).empty());
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, WritesThroughASymlinkToItsTarget) {
    const fs::path dir = TempDir();
    fs::create_directories(dir / "real");
    fs::create_directories(dir / "links");
    const fs::path target = dir / "real" / "out.json";
    ASSERT_TRUE(WriteFileAtomic(target, "old").ok());
    ASSERT_EQ(chmod(target.c_str(), 0600), 0);
    fs::create_symlink("../real/out.json", dir / "links" / "out.json");  // relative
    fs::create_symlink(dir / "links" / "out.json", dir / "links" / "chain.json");
    ASSERT_TRUE(WriteFileAtomic(dir / "links" / "chain.json", "new").ok());
    EXPECT_TRUE(fs::is_symlink(dir / "links" / "out.json"));
    EXPECT_TRUE(fs::is_symlink(dir / "links" / "chain.json"));
    EXPECT_EQ(Slurp(target), "new");
    EXPECT_EQ(ModeOf(target) & 07777, 0600u);
    // A dangling link: its target is created.
    fs::create_symlink("../real/fresh.json", dir / "links" / "fresh.json");
    ASSERT_TRUE(WriteFileAtomic(dir / "links" / "fresh.json", "fresh").ok());
    EXPECT_EQ(Slurp(dir / "real" / "fresh.json"), "fresh");
    EXPECT_TRUE(fs::is_symlink(dir / "links" / "fresh.json"));
    // A loop is an error naming the path.
    fs::create_symlink("loop-b", dir / "loop-a");
    fs::create_symlink("loop-a", dir / "loop-b");
    Status loop = WriteFileAtomic(dir / "loop-a", "x");
    ASSERT_FALSE(loop.ok());
    EXPECT_NE(loop.error().Message().find("loop-a: cannot write: too many levels"),
              std::string::npos);
    EXPECT_TRUE(Temporaries(dir).empty());
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, RefusesToReplaceSpecialFiles) {
    const fs::path dir = TempDir();
    const fs::path fifo = dir / "out.json";
    ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
    Status st = WriteFileAtomic(fifo, "x");
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(
        st.error().Message(),
        fifo.string() +
            ": cannot write: is a FIFO, not a regular file (outputs replace only regular files)");
    EXPECT_TRUE(S_ISFIFO(ModeOf(fifo)));
    EXPECT_FALSE(CheckWritable(fifo).ok());
    // Through a symlink, too.
    fs::create_symlink("out.json", dir / "link.json");
    EXPECT_FALSE(WriteFileAtomic(dir / "link.json", "x").ok());
    EXPECT_TRUE(S_ISFIFO(ModeOf(fifo)));
    // The real /dev/null is only checked, never written: the refusal comes before any write.
    Status null = CheckWritable("/dev/null");
    ASSERT_FALSE(null.ok());
    EXPECT_NE(null.error().Message().find("/dev/null: cannot write: is a character device"),
              std::string::npos);
    EXPECT_TRUE(S_ISCHR(ModeOf("/dev/null")));
    EXPECT_TRUE(Temporaries(dir).empty());
    fs::remove_all(dir);
}

TEST(WriteFileAtomic, RefusesAPrivateCharacterDevice) {
    if (geteuid() != 0) SPHOCC_SKIP_OR_FAIL() << "mknod of a character device needs root";
    const fs::path dir = TempDir();
    const fs::path null = dir / "null";
    ASSERT_EQ(mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)), 0);
    Status st = WriteFileAtomic(null, "x");
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().Message().find("is a character device"), std::string::npos);
    EXPECT_TRUE(S_ISCHR(ModeOf(null)));
    EXPECT_TRUE(Temporaries(dir).empty());
    fs::remove_all(dir);
}

TEST(CheckDistinctPaths, RefusesAnOutputThatIsAnInputOrAnotherOutput) {
    const fs::path dir = TempDir();
    const fs::path mesh = dir / "m.off";
    ASSERT_TRUE(WriteFileAtomic(mesh, "OFF").ok());
    fs::create_directories(dir / "sub");
    ASSERT_EQ(link(mesh.c_str(), (dir / "hard.off").c_str()), 0);
    fs::create_symlink("m.off", dir / "soft.off");
    const std::vector<RolePath> in = {{"the mesh", mesh}};
    auto refused = [&](const fs::path& out) { return !CheckDistinctPaths(in, {{"-o", out}}).ok(); };
    EXPECT_TRUE(refused(mesh));
    EXPECT_TRUE(refused(dir / "sub" / ".." / "m.off"));
    EXPECT_TRUE(refused(dir / "." / "m.off"));
    EXPECT_TRUE(refused(dir / "hard.off"));
    EXPECT_TRUE(refused(dir / "soft.off"));
    EXPECT_FALSE(refused(dir / "other.off"));
    Status st = CheckDistinctPaths(in, {{"--stats", dir / "soft.off"}});
    ASSERT_FALSE(st.ok());
    EXPECT_EQ(st.error().Message(), (dir / "soft.off").string() +
                                        ": --stats is the same file as the mesh '" + mesh.string() +
                                        "' (an output may not overwrite an input)");
    // Two outputs, neither existing yet.
    Status two =
        CheckDistinctPaths({}, {{"-o", dir / "x.json"}, {"--stats", dir / "sub/../x.json"}});
    ASSERT_FALSE(two.ok());
    EXPECT_NE(two.error().Message().find("--stats is the same file as -o"), std::string::npos);
    // Empty paths (options not given) are skipped.
    EXPECT_TRUE(CheckDistinctPaths({{"the mesh", mesh}, {"the sphere file", ""}},
                                   {{"-o", dir / "y.json"}, {"--stats", ""}, {"--diff", ""}})
                    .ok());
    fs::remove_all(dir);
}

TEST(StagedOutputs, RenamesEveryOutputOnlyAtCommit) {
    const fs::path dir = TempDir();
    ASSERT_TRUE(WriteFileAtomic(dir / "a.txt", "old a"));
    StagedOutputs staged;
    ASSERT_TRUE(staged.Add(dir / "a.txt", "new a"));
    ASSERT_TRUE(staged.Add([&] { return WriteFileAtomic(dir / "b.txt", "new b"); }));
    // Written, not yet in place.
    EXPECT_EQ(*ReadFile(dir / "a.txt"), "old a");
    EXPECT_FALSE(fs::exists(dir / "b.txt"));
    EXPECT_EQ(Temporaries(dir).size(), 2u);
    ASSERT_TRUE(staged.Commit());
    EXPECT_EQ(*ReadFile(dir / "a.txt"), "new a");
    EXPECT_EQ(*ReadFile(dir / "b.txt"), "new b");
    EXPECT_TRUE(Temporaries(dir).empty());
    // A write outside Add is not staged.
    ASSERT_TRUE(WriteFileAtomic(dir / "c.txt", "c"));
    EXPECT_EQ(*ReadFile(dir / "c.txt"), "c");
    fs::remove_all(dir);
}

TEST(StagedOutputs, AFailureLeavesEveryOutputAsItWas) {
    const fs::path dir = TempDir();
    ASSERT_TRUE(WriteFileAtomic(dir / "a.txt", "old a"));
    {
        StagedOutputs staged;
        ASSERT_TRUE(staged.Add(dir / "a.txt", "new a"));
        ASSERT_TRUE(staged.Add(dir / "b.txt", "new b"));
        // A write that fails (its target's name is too long) ...
        Status st = staged.Add(dir / std::string(300, 'n'), "x");
        EXPECT_FALSE(st);
        // ... and the stage is dropped without a commit: nothing changes, nothing is left.
    }
    EXPECT_EQ(*ReadFile(dir / "a.txt"), "old a");
    EXPECT_FALSE(fs::exists(dir / "b.txt"));
    EXPECT_TRUE(Temporaries(dir).empty());
    // A target that became a directory after staging fails the commit, which renames nothing.
    StagedOutputs staged;
    ASSERT_TRUE(staged.Add(dir / "a.txt", "new a"));
    ASSERT_TRUE(staged.Add(dir / "d", "new d"));
    fs::create_directory(dir / "d");
    Status st = staged.Commit();
    ASSERT_FALSE(st);
    EXPECT_NE(st.error().Message().find("is a directory"), std::string::npos)
        << st.error().Message();
    EXPECT_EQ(*ReadFile(dir / "a.txt"), "old a");
    EXPECT_TRUE(Temporaries(dir).empty());
    fs::remove_all(dir);
}

}  // namespace
}  // namespace sphocc
