#pragma once

// Whether the tests run under AddressSanitizer: GCC says so with
// __SANITIZE_ADDRESS__, clang through __has_feature. Under it, freed memory
// waits in quarantine (resident sizes say nothing of ours) and huge address
// space reservations fail.
#if defined(__SANITIZE_ADDRESS__)
#define FLUXEL_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLUXEL_ASAN 1
#endif
#endif

// ThreadSanitizer likewise (clang's __has_feature; GCC's __SANITIZE_THREAD__).
#if defined(__SANITIZE_THREAD__)
#define FLUXEL_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FLUXEL_TSAN 1
#endif
#endif

namespace fluxel::test {

#ifdef FLUXEL_ASAN
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif

#ifdef FLUXEL_TSAN
inline constexpr bool kThreadSanitizer = true;
#else
inline constexpr bool kThreadSanitizer = false;
#endif

}  // namespace fluxel::test
