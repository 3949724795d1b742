/// \file
/// Forced inlining, for small arithmetic that GCC keeps out of line in large functions (which
/// costs more than the arithmetic): FLEXLINK_INLINE for functions, FLEXLINK_INLINE_LAMBDA after a
/// lambda's parameter list.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define FLEXLINK_INLINE __attribute__((always_inline)) inline
#define FLEXLINK_INLINE_LAMBDA __attribute__((always_inline))
#else
#define FLEXLINK_INLINE inline
#define FLEXLINK_INLINE_LAMBDA
#endif
