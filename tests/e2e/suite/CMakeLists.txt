# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The scene suite (bench/suite/suite.py, bench/suite/README.md).
#
# e2e_suite_headline tests the headline claim on one suite scene: the built-in torus knot on a
# floor under a 2 x 2 area light (64 x 64, 100 photons, 16 light samples, one thread, about a
# second of CPU), rendered with the defaults under --visibility exact and --visibility spheres;
# the sphere image must stay within relMSE 0.01 and SSIM 0.98 of the exact one (it gives about
# 0.0005 and 0.998). The bounds separate the policies: the same command with
# `--policies none` (each point tests its own spheres and self-occludes) fails them with relMSE
# 0.037 and SSIM 0.83, and `--policies exclude` (no self-shadowing) with 0.018 and 0.975.
# e2e_suite_headline_can_fail runs it with `--policies none` and expects that failure.
#
# e2e_suite_open holds the same bounds on the two scenes of objects that spheres cannot stand
# for (docs/visibility.md, "Exact fallback"): a folded open curtain behind a knot, and an open box
# holding a knot. Without the fallback (the build before it) both fail: the box's spheres fill
# it and black out the knot (relMSE 0.037, SSIM 0.83), and the curtain's set (line Jaccard 0.68)
# casts a lens-shaped shadow (SSIM 0.974); with it, 0.0001 / 0.998 and 0.0002 / 0.998.
#
# e2e_suite_quick runs `suite.py --quick` (two scenes, tiny images, one thread; a few seconds of
# CPU): every scene writer, render, comparison and the table. e2e_suite_equal_time adds the
# equal-time pass (a 16-paths-per-pixel reference: it checks that the pass runs and writes its
# section, not its verdict).
if(NOT Python3_Interpreter_FOUND)
    return()  # only with SPHOCC_ALLOW_TEST_SKIPS (tests/CMakeLists.txt)
endif()
add_test(NAME e2e_suite_headline
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/suite/suite.py
                 --sphocc $<TARGET_FILE:sphocc> --scenes floor-knot --size 64 --photons 100
                 --light-samples 16 --threads 1 --repeat 1 --out none
                 --max-relmse 0.01 --min-ssim 0.98)
add_test(NAME e2e_suite_headline_can_fail
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/suite/suite.py
                 --sphocc $<TARGET_FILE:sphocc> --scenes floor-knot --size 64 --photons 100
                 --light-samples 16 --threads 1 --repeat 1 --out none
                 --max-relmse 0.01 --min-ssim 0.98 --policies none)
set_tests_properties(e2e_suite_headline_can_fail PROPERTIES
                     PASS_REGULAR_EXPRESSION "FAILED: floor-knot \\(none\\): relMSE")
add_test(NAME e2e_suite_open
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/suite/suite.py
                 --sphocc $<TARGET_FILE:sphocc> --scenes open-sheet,container --size 64
                 --photons 100 --light-samples 16 --threads 1 --repeat 1 --out none
                 --max-relmse 0.01 --min-ssim 0.98)
add_test(NAME e2e_suite_quick
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/suite/suite.py
                 --sphocc $<TARGET_FILE:sphocc> --quick)
add_test(NAME e2e_suite_equal_time
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/bench/suite/suite.py
                 --sphocc $<TARGET_FILE:sphocc> --quick --scenes floor-knot --equal-time
                 --reference-spp 16)
set_tests_properties(e2e_suite_equal_time PROPERTIES
                     PASS_REGULAR_EXPRESSION "closer to the reference than the exact render on [01] of 1 scenes")
set_tests_properties(e2e_suite_headline e2e_suite_headline_can_fail e2e_suite_open e2e_suite_quick
                     e2e_suite_equal_time PROPERTIES
                     TIMEOUT 300 LABELS "e2e;suite;smoke")
