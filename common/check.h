// Checks of programming errors (never of user input, which throws
// rc5d::Error). A failed check prints where and both operands, then aborts.
// RC5D_DCHECK* cost nothing unless the build defines RC5D_DEBUG_CHECKS
// (the debug and asan presets do).
#pragma once

#include <sstream>
#include <string>

namespace rc5d::detail {

[[noreturn]] void check_failed(const char* file, int line, const std::string& what);

template <typename A, typename B>
std::string describe_operands(const char* expr, const A& a, const B& b) {
    std::ostringstream out;
    out << expr << " (" << a << " vs " << b << ")";
    return out.str();
}

}  // namespace rc5d::detail

#define RC5D_CHECK(cond)                                             \
    do {                                                             \
        if (!(cond)) [[unlikely]]                                    \
            ::rc5d::detail::check_failed(__FILE__, __LINE__, #cond); \
    } while (false)

#define RC5D_CHECK_OP_(a, b, op)                                                                \
    do {                                                                                        \
        const auto& rc5d_check_a_ = (a);                                                        \
        const auto& rc5d_check_b_ = (b);                                                        \
        if (!(rc5d_check_a_ op rc5d_check_b_)) [[unlikely]]                                     \
            ::rc5d::detail::check_failed(__FILE__, __LINE__,                                    \
                                         ::rc5d::detail::describe_operands(                     \
                                             #a " " #op " " #b, rc5d_check_a_, rc5d_check_b_)); \
    } while (false)

#define RC5D_CHECK_EQ(a, b) RC5D_CHECK_OP_(a, b, ==)
#define RC5D_CHECK_NE(a, b) RC5D_CHECK_OP_(a, b, !=)
#define RC5D_CHECK_LT(a, b) RC5D_CHECK_OP_(a, b, <)
#define RC5D_CHECK_LE(a, b) RC5D_CHECK_OP_(a, b, <=)
#define RC5D_CHECK_GT(a, b) RC5D_CHECK_OP_(a, b, >)
#define RC5D_CHECK_GE(a, b) RC5D_CHECK_OP_(a, b, >=)

#if defined(RC5D_DEBUG_CHECKS)
#define RC5D_DCHECK(cond) RC5D_CHECK(cond)
#define RC5D_DCHECK_LT(a, b) RC5D_CHECK_LT(a, b)
#define RC5D_DCHECK_LE(a, b) RC5D_CHECK_LE(a, b)
#else
#define RC5D_DCHECK(cond) \
    do {                  \
    } while (false && (cond))
#define RC5D_DCHECK_LT(a, b) RC5D_DCHECK((a) < (b))
#define RC5D_DCHECK_LE(a, b) RC5D_DCHECK((a) <= (b))
#endif
