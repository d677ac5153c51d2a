// FNV-1a 64-bit: content hashes for caches and checksums for image files.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace grug {

class Fnv1a {
public:
    void addBytes(const void* data, size_t n)
    {
        const auto* p = static_cast<const unsigned char*>(data);
        for (size_t i = 0; i < n; ++i) {
            m_h ^= p[i];
            m_h *= 0x100000001b3ull;
        }
    }
    template <typename T>
    void add(const T& v)
    {
        addBytes(&v, sizeof(T));
    }
    void add(const std::string& s)
    {
        add(uint64_t(s.size()));
        addBytes(s.data(), s.size());
    }
    uint64_t value() const { return m_h; }

private:
    uint64_t m_h = 0xcbf29ce484222325ull;
};

std::string hex64(uint64_t v);

} // namespace grug
