sphocc_module(core
    SOURCES log.cpp file.cpp json_strict.cpp
    HEADERS error.h log.h timer.h file.h cache_line.h json_strict.h hash.h
    DEPS TBB::tbb nlohmann_json::nlohmann_json)
