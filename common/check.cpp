#include "common/check.h"

#include <cstdio>
#include <cstdlib>

namespace rc5d::detail {

void check_failed(const char* file, int line, const std::string& what) {
    std::fprintf(stderr, "rc5d-cpu: internal error: %s:%d: check failed: %s\n", file, line,
                 what.c_str());
    std::fflush(stderr);
    std::abort();
}

}  // namespace rc5d::detail
