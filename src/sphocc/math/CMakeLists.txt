sphocc_module(math HEADERS vec.h rng.h sampling.h sphere.h hilbert.h DEPS sphocc_simd)
