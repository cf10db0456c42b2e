// What every fuzz target here checks besides "no crash, no hang, no leak,
// no undefined behaviour" (libFuzzer with ASan and UBSan): bad input must be
// refused with the loader's own error type, whose message begins with the
// name the input was given (the file, then line and field where the loader
// knows them). Anything else that escapes (std::out_of_range from a vector,
// a JSON or YAML library exception without the file's name, ...) is a
// finding: printed and aborted, so that libFuzzer saves the input.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

namespace stabnet::fuzz {

inline const char* kInputName = "fuzz-input";

[[noreturn]] inline void finding(const char* what, const char* message) {
    std::fprintf(stderr, "fuzz finding: %s: %s\n", what, message);
    std::abort();
}

// Runs `load`; accepts success or an exception of type E that names the input.
template <class E, class F>
void expectCleanRefusal(F&& load) {
    try {
        load();
    } catch (const E& e) {
        if (std::string(e.what()).rfind(kInputName, 0) != 0)
            finding("the error does not begin with the input's name", e.what());
    } catch (const std::exception& e) {
        finding(typeid(e).name(), e.what());
    }
}

}  // namespace stabnet::fuzz
