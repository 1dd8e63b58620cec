// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
#include <filesystem>
#include <gtest/gtest.h>
#include <string>

#include <sphocc/core/file.h>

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

}  // namespace
}  // namespace sphocc
