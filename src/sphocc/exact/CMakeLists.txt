sphocc_module(exact
    SOURCES exact_scene.cpp
    HEADERS exact_scene.h
    DEPS sphocc_core sphocc_math sphocc_mesh
    PRIVATE_DEPS embree)
