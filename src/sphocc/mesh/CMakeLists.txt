sphocc_module(mesh
    SOURCES triangle_mesh.cpp mesh_io.cpp builtin_shapes.cpp surface_sampling.cpp
    HEADERS triangle_mesh.h surface_sampling.h mesh_surface.h
    DEPS sphocc_core sphocc_math
    PRIVATE_DEPS assimp::assimp)
