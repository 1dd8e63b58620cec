# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Images: EXR/PNG I/O, tone mapping and comparison metrics (docs/rendering.md, "Image comparison").
sphocc_module(image
    SOURCES image_io.cpp metrics.cpp texture.cpp
    HEADERS image.h image_io.h metrics.h pixel_bounds.h texture.h
    INTERNAL_HEADERS png_decode.h
    DEPS sphocc_core sphocc_math
    PRIVATE_DEPS OpenEXR::OpenEXR OpenEXR::OpenEXRUtil PNG::PNG JPEG::JPEG)
