sphocc_module(core
    SOURCES log.cpp file.cpp
    HEADERS error.h log.h timer.h file.h cache_line.h
    DEPS TBB::tbb)
