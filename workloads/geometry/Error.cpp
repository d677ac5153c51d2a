#include "geometry/Error.h"

namespace grug {

void checkFailed(const char* expr, const char* file, int line, const std::string& msg)
{
    std::ostringstream os;
    os << "internal error (bug in grugsim): " << file << ":" << line << ": check '" << expr << "' failed: " << msg;
    throw std::logic_error(os.str());
}

} // namespace grug
