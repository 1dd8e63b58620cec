# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Image I/O round trips, bad image files, and the comparison metrics on known cases.
sphocc_test(image_io_test SOURCES image_io_test.cpp exr_layout_test.cpp DEPS sphocc_image)
sphocc_test(metrics_test SOURCES metrics_test.cpp DEPS sphocc_image)
sphocc_test(texture_test SOURCES texture_test.cpp DEPS sphocc_image JPEG::JPEG)
