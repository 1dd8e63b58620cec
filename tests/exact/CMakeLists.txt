sphocc_test(exact_test SOURCES exact_scene_test.cpp DEPS sphocc_exact)
