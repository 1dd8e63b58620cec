// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Command-line flags of the render benchmarks: "--name value" pairs, each known name writing an
// int or a string.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <string>

namespace sphocc::bench {

struct IntFlag {
    const char* name;
    int* value;
};
struct StringFlag {
    const char* name;
    std::string* value;
};

// False (after a message naming `program` and the flag) for an unknown flag or a missing value.
inline bool ParseFlags(int argc, char** argv, const char* program,
                       std::initializer_list<IntFlag> ints,
                       std::initializer_list<StringFlag> strings = {}) {
    for (int i = 1; i < argc; i += 2) {
        const std::string flag = argv[i];
        if (i + 1 >= argc) {
            std::fprintf(stderr, "%s: %s needs a value\n", program, argv[i]);
            return false;
        }
        bool known = false;
        for (const IntFlag& f : ints) {
            if (flag == f.name) {
                *f.value = std::atoi(argv[i + 1]);
                known = true;
            }
        }
        for (const StringFlag& f : strings) {
            if (flag == f.name) {
                *f.value = argv[i + 1];
                known = true;
            }
        }
        if (!known) {
            std::fprintf(stderr, "%s: unknown flag %s\n", program, argv[i]);
            return false;
        }
    }
    return true;
}

}  // namespace sphocc::bench
