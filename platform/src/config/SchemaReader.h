// Reads a module's config struct from its TOML table by visiting the struct's
// describe() (modules/common/ConfigSchema.h): each key is read with the field's
// current value as its default, range-checked and documented by Config, with its
// origin in every error. readTable(c, "dram", cfg) reads dram.* into cfg.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "Config.h"
#include "ConfigSchema.h"

namespace grug {

class SchemaReader {
public:
    SchemaReader(Config& c, std::string table) : m_c(c), m_prefix(std::move(table) + ".") {}

    template <class T> void count(const char* key, T& field, int64_t min, int64_t max, const char* doc)
    {
        field = T(m_c.getInt(m_prefix + key, int64_t(field), min, max, doc));
    }
    template <class T> void pow2(const char* key, T& field, uint64_t min, uint64_t max, const char* doc)
    {
        field = T(m_c.getPow2(m_prefix + key, uint64_t(field), min, max, doc));
    }
    void real(const char* key, double& field, double min, double max, const char* doc)
    {
        field = m_c.getDouble(m_prefix + key, field, min, max, doc);
    }
    // The key's value times scale, rounded to the nearest integer (ns -> ps, GB/s -> B/s).
    void scaled(const char* key, uint64_t& field, double scale, double min, double max, const char* doc)
    {
        field = uint64_t(std::llround(m_c.getDouble(m_prefix + key, double(field) / scale, min, max, doc) * scale));
    }
    void flag(const char* key, bool& field, const char* doc) { field = m_c.getBool(m_prefix + key, field, doc); }
    void text(const char* key, std::string& field, const char* doc)
    {
        field = m_c.getString(m_prefix + key, field, doc);
    }
    template <class T> void choice(const char* key, T& field, Choices<T> options, const char* doc)
    {
        std::vector<std::string> names;
        std::string def;
        for (const auto& [name, value] : options) {
            names.push_back(name);
            if (value == field) def = name;
        }
        field = (options.begin() + m_c.getChoice(m_prefix + key, def, names, doc))->second;
    }
    // A sub-table: name.* of this table, read by the struct's own describe().
    template <class S> void table(const char* name, S& sub)
    {
        SchemaReader inner(m_c, m_prefix + name);
        sub.describe(inner);
    }

private:
    Config& m_c;
    std::string m_prefix;
};

template <class S> void readTable(Config& c, const std::string& table, S& s)
{
    SchemaReader r(c, table);
    s.describe(r);
}

} // namespace grug
