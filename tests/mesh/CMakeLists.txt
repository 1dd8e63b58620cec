sphocc_test(mesh_test SOURCES triangle_mesh_test.cpp DEPS sphocc_mesh)
