/* api.h — TSIM_API marks the functions of libtsim's public C API (docs/embedding.md).
 * libtsim is built with -fvisibility=hidden, so only what is marked here is exported
 * from libtsim.so; everything a file of the engine shares with another (the names
 * ending in `_`) stays inside the library (tests/system/test_symbols.lua). */
#ifndef TSIM_API_H
#define TSIM_API_H
#if defined(__GNUC__) || defined(__clang__)
#define TSIM_API __attribute__((visibility("default")))
#else
#define TSIM_API
#endif
#endif
