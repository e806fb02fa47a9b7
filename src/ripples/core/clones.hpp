// RIPPLES_CLONES: compile a kernel three times, for AVX-512, AVX2 and plain x86-64, the one run
// chosen when the program starts by the CPU it runs on (GCC's target_clones; the rest of the code
// is built for plain x86-64, so that one binary runs everywhere). A file with cloned kernels is
// built with -ffp-contract=off (src/CMakeLists.txt), so that no clone contracts into FMA and every
// clone gives the plain code's numbers bit for bit.
// No clones under the sanitizers, whose run-time starts after the clones' resolver runs (it
// crashed TSan): g++ says so with __SANITIZE_*__, clang with __has_feature.
#pragma once

#if defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
#define RIPPLES_NO_CLONES
#endif
#endif
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define RIPPLES_NO_CLONES
#endif
#if defined(__x86_64__) && defined(__linux__) && defined(__has_attribute) && !defined(RIPPLES_NO_CLONES)
#if __has_attribute(target_clones)
#define RIPPLES_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif
#endif
#ifndef RIPPLES_CLONES
#define RIPPLES_CLONES
#endif
