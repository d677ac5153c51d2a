// Config: loading, layering and the typed getters. The rendering of the
// resolved configuration and of the key documentation is in ConfigOutput.cpp.
#include "Config.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include <toml++/toml.h>

#include "TomlText.h"
#include "geometry/Error.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

// --set sits above every file, as one layer: any --set key overrides a --set preset,
// whatever the order of the flags.
constexpr int kSetLayer = 1 << 30;

std::string formatDouble(double v)
{
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    // TOML needs a float to look like one; inf and nan are valid as they are.
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

std::string quoteToml(const std::string& s)
{
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
        case '"':
            out += "\\\"";
            break;
        case '\\':
            out += "\\\\";
            break;
        case '\n':
            out += "\\n";
            break;
        case '\t':
            out += "\\t";
            break;
        case '\r':
            out += "\\r";
            break;
        default:
            if (c < 0x20 || c == 0x7f) {
                char buf[8];
                std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
                out += buf;
            } else {
                out += char(c);
            }
        }
    }
    return out + "\"";
}

// TOML text of a node: arrays and inline tables rendered here, not by toml++'s
// formatter, whose line-width estimate casts log10 of a float below 1 to size_t
// (undefined behaviour, found by fuzz_config: any array holding 0.5).
std::string tomlText(const toml::node& n)
{
    if (auto* i = n.as_integer()) return std::to_string(i->get());
    if (auto* f = n.as_floating_point()) return formatDouble(f->get());
    if (auto* b = n.as_boolean()) return b->get() ? "true" : "false";
    if (auto* s = n.as_string()) return quoteToml(s->get());
    std::string out;
    if (auto* a = n.as_array()) {
        for (const toml::node& e : *a) out += (out.empty() ? "" : ", ") + tomlText(e);
        return "[" + out + "]";
    }
    if (auto* t = n.as_table()) {
        for (auto&& [k, v] : *t) {
            const std::string key(k.str());
            const bool bare = !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
                return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
            });
            out += (out.empty() ? "" : ", ") + (bare ? key : quoteToml(key)) + " = " + tomlText(v);
        }
        return "{" + out + "}";
    }
    std::ostringstream os; // dates and times
    n.visit([&](auto&& node) { os << node; });
    return os.str();
}

Config::Value valueOf(const toml::node& n)
{
    Config::Value v;
    if (auto* x = n.as_integer()) {
        v.kind = Config::Value::Kind::Int;
        v.i = x->get();
    } else if (auto* f = n.as_floating_point()) {
        v.kind = Config::Value::Kind::Double;
        v.d = f->get();
    } else if (auto* b = n.as_boolean()) {
        v.kind = Config::Value::Kind::Bool;
        v.b = b->get();
    } else if (auto* s = n.as_string()) {
        v.kind = Config::Value::Kind::String;
        v.s = s->get();
    } else {
        v.kind = Config::Value::Kind::Other;
        v.s = tomlText(n);
    }
    return v;
}

Config::Value intValue(int64_t i)
{
    Config::Value v;
    v.kind = Config::Value::Kind::Int;
    v.i = i;
    return v;
}
Config::Value doubleValue(double d)
{
    Config::Value v;
    v.kind = Config::Value::Kind::Double;
    v.d = d;
    return v;
}
Config::Value boolValue(bool b)
{
    Config::Value v;
    v.kind = Config::Value::Kind::Bool;
    v.b = b;
    return v;
}
Config::Value stringValue(const std::string& s)
{
    Config::Value v;
    v.kind = Config::Value::Kind::String;
    v.s = s;
    return v;
}

// Parses --set / preset value text as a TOML value; anything that is not exactly one
// TOML value (bare words, "a = b", garbage) is the string itself.
Config::Value parseValueText(const std::string& text)
{
    if (!screenTomlText("v = " + text).ok) return stringValue(text); // toml++ could not parse it safely
    try {
        toml::table t = toml::parse("v = " + text);
        if (t.size() == 1) {
            if (const toml::node* n = t.get("v"); n && !n->is_table()) return valueOf(*n);
        }
    } catch (const toml::parse_error&) {
    }
    return stringValue(text);
}

bool validKey(const std::string& key)
{
    if (key.empty() || key.front() == '.' || key.back() == '.' || key.find("..") != std::string::npos) return false;
    return std::all_of(key.begin(), key.end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
               c == '.';
    });
}

struct Flat {
    std::string key;
    Config::Value value;
    int line = 0;
};

void flatten(const toml::table& t, const std::string& prefix, bool top, std::vector<Flat>& out)
{
    for (auto&& [k, node] : t) {
        const std::string name(k.str());
        if (top && name == "include") continue; // handled by loadFile
        const std::string key = prefix.empty() ? name : prefix + "." + name;
        if (const toml::table* sub = node.as_table()) {
            flatten(*sub, key, false, out);
            continue;
        }
        out.push_back({key, valueOf(node), int(node.source().begin.line)});
    }
}

std::string canonicalOf(const std::string& path)
{
    std::error_code ec;
    fs::path c = fs::weakly_canonical(path, ec);
    return ec ? fs::absolute(path).lexically_normal().string() : c.string();
}

std::string rangeText(const std::string& lo, const std::string& hi)
{
    return lo + ".." + hi;
}

} // namespace

std::string Config::Value::toml() const
{
    switch (kind) {
    case Kind::Int:
        return std::to_string(i);
    case Kind::Double:
        return formatDouble(d);
    case Kind::Bool:
        return b ? "true" : "false";
    case Kind::String:
        return quoteToml(s);
    case Kind::Other:
        return s;
    case Kind::None:
        break;
    }
    return "";
}

Config Config::fromFile(const std::string& path)
{
    Config c;
    c.load(path);
    return c;
}

void Config::load(const std::string& path)
{
    std::vector<std::pair<std::string, std::string>> chain;
    loadFile(path, chain);
}

void Config::loadFile(const std::string& path, std::vector<std::pair<std::string, std::string>>& chain)
{
    const toml::table tbl = parseTomlFile(path, "config file");
    chain.emplace_back(canonicalOf(path), path);
    m_loadedFiles.push_back(path);

    // Includes first, so that this file's own keys land in a higher layer.
    if (const toml::node* inc = tbl.get("include")) {
        const std::string where = path + ":" + std::to_string(inc->source().begin.line);
        std::vector<std::string> names;
        if (auto* s = inc->as_string()) {
            names.push_back(s->get());
        } else if (auto* arr = inc->as_array()) {
            for (const toml::node& n : *arr) {
                auto* s2 = n.as_string();
                if (!s2) throw InputError(where + ": include: must be a string or an array of strings");
                names.push_back(s2->get());
            }
        } else {
            throw InputError(where + ": include: must be a string or an array of strings");
        }
        for (const std::string& name : names) {
            const std::string resolved = (fs::path(path).parent_path() / name).lexically_normal().string();
            std::error_code ec;
            if (!fs::is_regular_file(resolved, ec))
                throw InputError(where + ": include '" + name + "': file not found (looked for " + resolved + ")");
            const std::string canon = canonicalOf(resolved);
            for (const auto& [c, shown] : chain) {
                if (c != canon) continue;
                std::string cycle;
                bool on = false;
                for (const auto& [c2, shown2] : chain) {
                    on = on || c2 == canon;
                    if (on) cycle += shown2 + " -> ";
                }
                throw InputError(where + ": include cycle: " + cycle + resolved);
            }
            loadFile(resolved, chain);
        }
    }

    std::vector<Flat> flat;
    flatten(tbl, "", true, flat);
    const int layer = m_nextLayer++;
    for (Flat& f : flat) {
        Entry e;
        e.value = std::move(f.value);
        e.origin = path + ":" + std::to_string(f.line);
        e.layer = layer;
        put(f.key, std::move(e));
    }
    chain.pop_back();
}

void Config::put(const std::string& key, Entry e)
{
    // No schema key is both a value and a table, so a leaf where a table is (`run = 5`
    // beside run.mode from a flag) is never replaced by the other: it stays, no getter
    // reads it, and checkAllRead reports it as an unknown key.
    m_entries[key] = std::move(e);
}

void Config::set(const std::string& key, const std::string& valueText, const std::string& origin)
{
    if (!validKey(key)) throw InputError(origin + ": '" + key + "' is not a valid key (expected e.g. core.count)");
    Entry e;
    e.value = parseValueText(valueText);
    e.origin = origin;
    e.layer = kSetLayer;
    put(key, std::move(e));
}

void Config::setAssignment(const std::string& keyEqualsValue)
{
    const size_t eq = keyEqualsValue.find('=');
    auto trim = [](std::string s) {
        const size_t a = s.find_first_not_of(" \t");
        const size_t b = s.find_last_not_of(" \t");
        return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
    };
    if (eq == std::string::npos || trim(keyEqualsValue.substr(0, eq)).empty())
        throw InputError("--set '" + keyEqualsValue + "': expected key=value");
    set(trim(keyEqualsValue.substr(0, eq)), trim(keyEqualsValue.substr(eq + 1)));
}

void Config::applyPreset(const std::string& presetKey, const std::vector<std::pair<std::string, std::string>>& values)
{
    auto p = m_entries.find(presetKey);
    if (p == m_entries.end()) return;
    const int layer = p->second.layer;
    const std::string from = p->second.origin + " (" + presetKey + " = " + p->second.value.toml() + ")";
    for (const auto& [key, text] : values) {
        auto it = m_entries.find(key);
        if (it != m_entries.end() && it->second.layer >= layer) continue;
        Entry e;
        e.value = parseValueText(text);
        e.origin = from;
        e.layer = layer;
        put(key, std::move(e));
    }
}

const Config::Entry* Config::lookup(const std::string& key)
{
    auto it = m_entries.find(key);
    if (it == m_entries.end()) return nullptr;
    it->second.read = true;
    return &it->second;
}

Config::KeyInfo& Config::registerKey(const std::string& key, const std::string& type, const Value& def,
                                     const std::string& range, const char* doc)
{
    auto [it, fresh] = m_registryIndex.emplace(key, m_registry.size());
    if (fresh) m_registry.emplace_back();
    KeyInfo& k = m_registry[it->second];
    k.key = key;
    k.type = type;
    k.defaultToml = def.toml();
    k.range = range;
    k.doc = doc ? doc : "";
    k.effective = def;
    return k;
}

void Config::failValue(const std::string& key, const Entry& e, const std::string& message) const
{
    throw InputError(e.origin + ": " + key + ": " + message + " (got " + e.value.toml() + ")");
}

void Config::fail(const std::string& key, const std::string& message) const
{
    auto it = m_entries.find(key);
    if (it != m_entries.end()) failValue(key, it->second, message);
    auto r = m_registryIndex.find(key);
    const std::string got = r == m_registryIndex.end() ? "" : " (got " + m_registry[r->second].effective.toml() + ")";
    throw InputError("default: " + key + ": " + message + got);
}

std::string Config::origin(const std::string& key) const
{
    auto it = m_entries.find(key);
    return it == m_entries.end() ? "default" : it->second.origin;
}

int Config::layerOf(const std::string& key) const
{
    auto it = m_entries.find(key);
    return it == m_entries.end() ? -1 : it->second.layer;
}

int64_t Config::getInt(const std::string& key, int64_t def, int64_t min, int64_t max, const char* doc)
{
    GRUG_CHECK(def >= min && def <= max, key << ": default " << def << " outside its own range");
    const std::string range = rangeText(std::to_string(min), std::to_string(max));
    KeyInfo& info = registerKey(key, "int", intValue(def), range, doc);
    const Entry* e = lookup(key);
    if (!e) return def;
    if (e->value.kind != Value::Kind::Int) failValue(key, *e, "expected an integer");
    if (e->value.i < min || e->value.i > max) failValue(key, *e, "must be in " + range);
    info.effective = e->value;
    return e->value.i;
}

double Config::getDouble(const std::string& key, double def, double min, double max, const char* doc)
{
    GRUG_CHECK(def >= min && def <= max, key << ": default " << def << " outside its own range");
    const std::string range = rangeText(formatDouble(min), formatDouble(max));
    KeyInfo& info = registerKey(key, "float", doubleValue(def), range, doc);
    const Entry* e = lookup(key);
    if (!e) return def;
    double v = 0;
    if (e->value.kind == Value::Kind::Double)
        v = e->value.d;
    else if (e->value.kind == Value::Kind::Int) // 15 where 15.0 is meant
        v = double(e->value.i);
    else
        failValue(key, *e, "expected a number");
    if (!(v >= min && v <= max)) failValue(key, *e, "must be in " + range);
    info.effective = doubleValue(v);
    return v;
}

bool Config::getBool(const std::string& key, bool def, const char* doc)
{
    KeyInfo& info = registerKey(key, "bool", boolValue(def), "true, false", doc);
    const Entry* e = lookup(key);
    if (!e) return def;
    if (e->value.kind != Value::Kind::Bool) failValue(key, *e, "expected true or false");
    info.effective = e->value;
    return e->value.b;
}

std::string Config::getString(const std::string& key, const std::string& def, const char* doc)
{
    KeyInfo& info = registerKey(key, "string", stringValue(def), "", doc);
    const Entry* e = lookup(key);
    if (!e) return def;
    if (e->value.kind != Value::Kind::String) failValue(key, *e, "expected a string");
    info.effective = e->value;
    return e->value.s;
}

std::string Config::getEnum(const std::string& key, const std::string& def, const std::vector<std::string>& choices,
                            const char* doc)
{
    GRUG_CHECK(std::find(choices.begin(), choices.end(), def) != choices.end(), key << ": default not a choice");
    std::string list;
    for (const std::string& c : choices) list += (list.empty() ? "" : ", ") + (c.empty() ? std::string("\"\"") : c);
    KeyInfo& info = registerKey(key, "enum", stringValue(def), list, doc);
    const Entry* e = lookup(key);
    if (!e) return def;
    if (e->value.kind != Value::Kind::String || std::find(choices.begin(), choices.end(), e->value.s) == choices.end())
        failValue(key, *e, "must be one of " + list);
    info.effective = e->value;
    return e->value.s;
}

size_t Config::getChoice(const std::string& key, const std::string& def, const std::vector<std::string>& choices,
                         const char* doc)
{
    const std::string v = getEnum(key, def, choices, doc);
    return size_t(std::find(choices.begin(), choices.end(), v) - choices.begin());
}

uint64_t Config::getPow2(const std::string& key, uint64_t def, uint64_t min, uint64_t max, const char* doc)
{
    auto pow2 = [](uint64_t v) { return v != 0 && (v & (v - 1)) == 0; };
    GRUG_CHECK(pow2(def) && def >= min && def <= max && max <= uint64_t(INT64_MAX), key << ": bad default");
    const std::string range = rangeText(std::to_string(min), std::to_string(max));
    KeyInfo& info = registerKey(key, "int", intValue(int64_t(def)), "power of two in " + range, doc);
    const Entry* e = lookup(key);
    if (!e) return def;
    if (e->value.kind != Value::Kind::Int) failValue(key, *e, "expected an integer");
    const int64_t v = e->value.i;
    if (v <= 0 || !pow2(uint64_t(v)) || uint64_t(v) < min || uint64_t(v) > max)
        failValue(key, *e, "must be a power of two in " + range);
    info.effective = e->value;
    return uint64_t(v);
}

} // namespace grug
