// How a module declares its configuration: once, in its own config struct. The
// field's initialiser is the default; a describe() member template names the key
// (within the struct's TOML table), the range and the doc string, beside the field:
//
//     struct ThingConfig {
//         uint32_t latencyCycles = 2;
//         template <class V> void describe(V& v)
//         {
//             v.count("latency_cycles", latencyCycles, 0, kMaxConfigCycles, "Access latency in core cycles.");
//         }
//     };
//
// The platform visits describe() with a reader (platform/src/config/SchemaReader.h)
// that reads, range-checks and documents every key with its origin; nothing else
// names these keys, so a key that is read always reaches the struct the module
// takes. No SystemC and no config library here: a visitor is any class with
//   count(key, integer&, min, max, doc)       an integer in [min, max]
//   pow2(key, integer&, min, max, doc)        a power of two in [min, max]
//   real(key, double&, min, max, doc)         a number in [min, max]
//   scaled(key, uint64_t&, scale, min, max, doc)  a number in [min, max] stored x scale, rounded
//   flag(key, bool&, doc)
//   text(key, std::string&, doc)
//   choice(key, T&, Choices<T>{{"name", value}, ...}, doc)  one of the named values
#pragma once

#include <cstdint>
#include <initializer_list>
#include <utility>

namespace grug {

// The named values of a choice key, in documentation order.
template <class T> using Choices = std::initializer_list<std::pair<const char*, T>>;

// The upper bound of every *_cycles key.
constexpr int64_t kMaxConfigCycles = 1000000;

} // namespace grug
