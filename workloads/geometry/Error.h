// Errors shared by every room. InputError is a user mistake (bad file, bad key,
// bad flag): main prints it and exits with code 2. GRUG_CHECK guards model
// invariants: a failure is a bug in grugsim, reported loudly.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace grug {

class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

[[noreturn]] void checkFailed(const char* expr, const char* file, int line, const std::string& msg);

} // namespace grug

#define GRUG_CHECK(expr, msg)                                                                                          \
    do {                                                                                                               \
        if (!(expr)) {                                                                                                 \
            std::ostringstream grugCheckOs_;                                                                           \
            grugCheckOs_ << msg;                                                                                       \
            ::grug::checkFailed(#expr, __FILE__, __LINE__, grugCheckOs_.str());                                        \
        }                                                                                                              \
    } while (0)
