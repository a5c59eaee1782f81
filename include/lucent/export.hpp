// Symbol visibility of the shared library: it is built with hidden visibility, and every public
// header wraps its declarations in LUCENT_API_BEGIN / LUCENT_API_END, so exactly the public API
// (include/lucent/) is exported. LUCENT_API marks a single declaration outside such a region.
#pragma once

#if defined(_WIN32)
#define LUCENT_API
#define LUCENT_API_BEGIN
#define LUCENT_API_END
#else
#define LUCENT_API __attribute__((visibility("default")))
#define LUCENT_API_BEGIN _Pragma("GCC visibility push(default)")
#define LUCENT_API_END _Pragma("GCC visibility pop")
#endif
