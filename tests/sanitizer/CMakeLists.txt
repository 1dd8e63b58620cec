# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Checks of the sanitizer set-up itself, registered in sanitizer builds only (SPHOCC_SANITIZE).
# planted_leak leaks inside tbb::parallel_for; the test passes only when LeakSanitizer reports
# that leak, with the project's suppressions (scripts/lsan-suppressions.txt) in force, so a
# suppression broad enough to hide leaks on TBB threads fails it (docs/robustness.md).
if(SPHOCC_SANITIZE)
    add_executable(planted_leak planted_leak.cpp)
    target_link_libraries(planted_leak PRIVATE TBB::tbb)
    add_test(NAME sanitizer_reports_a_leak_in_a_tbb_task COMMAND planted_leak)
    set_tests_properties(sanitizer_reports_a_leak_in_a_tbb_task PROPERTIES
        LABELS "sanitizer"
        TIMEOUT 120
        ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/scripts/lsan-suppressions.txt:print_suppressions=0"
        PASS_REGULAR_EXPRESSION "LeakSanitizer: detected memory leaks.*SphoccPlantedLeakInTbbTask")
endif()
