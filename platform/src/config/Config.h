// Experiment configuration: TOML files with includes, `--set key=value`
// overrides, typed getters that validate and mark keys as read, an unknown-key
// check (pbrt's ReportUnused), and the resolved configuration written back as
// TOML/JSON (gem5's config.ini: the definitive record of what was simulated).
//
// Precedence, lowest first: included files (in the order listed), the including
// file, then every --set. Each file is one "layer". A preset key (dram.preset,
// workload.preset) is expanded in the layer where it is written: its values
// replace keys from lower layers (e.g. base.toml) but not keys written in the
// same file, in files that include it, or by --set.
//
// The schema lives in Params.cpp; this class only knows keys as the getters
// name them. Every getter also records the key's type, default, range and doc
// string, from which documentation() and the resolved output are rendered.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace grug {

// A command-line flag that is shorthand for one config key (`--width 64` is
// workload.width = 64); errors about the value name the flag.
struct FlagOverride {
    std::string flag, key, value;
};

class Config {
public:
    // A leaf value as it came from TOML (or from a getter's default).
    struct Value {
        enum class Kind { None, Int, Double, Bool, String, Other };
        Kind kind = Kind::None;
        int64_t i = 0;
        double d = 0;
        bool b = false;
        std::string s;            // String: the string; Other: its TOML text (arrays, dates)
        std::string toml() const; // TOML text of the value, e.g. 8, 1.5, "x"
    };

    // One registered key: what the schema asked for and what it got.
    struct KeyInfo {
        std::string key;  // dotted, e.g. "core.count"
        std::string type; // int, float, bool, string, enum
        std::string defaultToml;
        std::string range; // "1..1024", "sah, prims", "" when unconstrained
        std::string doc;
        Value effective; // value after defaults, presets and overrides
    };

    Config() = default;

    // Loads a file (and its includes) as new layers above what is already loaded.
    void load(const std::string& path);
    // Every file load() read (the top file and its includes), as given, in load order.
    const std::vector<std::string>& loadedFiles() const { return m_loadedFiles; }
    static Config fromFile(const std::string& path);

    // `--set key=value`: the value text is parsed as a TOML value; text that is not
    // valid TOML (bare words such as frfcfs) is taken as a string. `origin` is what
    // errors name: "--set", or the flag that is shorthand for the key ("--width").
    void set(const std::string& key, const std::string& valueText, const std::string& origin = "--set");
    void setAssignment(const std::string& keyEqualsValue); // "core.count=8"

    // Expands a preset: when presetKey is present, each (key, TOML value text) in
    // values replaces that key unless it was written in the preset's layer or above.
    void applyPreset(const std::string& presetKey, const std::vector<std::pair<std::string, std::string>>& values);

    // Typed getters. Each marks the key as read, registers it for documentation and
    // throws InputError "origin: key: message (got VALUE)" when the value is invalid.
    int64_t getInt(const std::string& key, int64_t def, int64_t min, int64_t max, const char* doc);
    double getDouble(const std::string& key, double def, double min, double max, const char* doc);
    bool getBool(const std::string& key, bool def, const char* doc);
    std::string getString(const std::string& key, const std::string& def, const char* doc);
    std::string getEnum(const std::string& key, const std::string& def, const std::vector<std::string>& choices,
                        const char* doc);
    uint64_t getPow2(const std::string& key, uint64_t def, uint64_t min, uint64_t max, const char* doc);
    // getEnum returning the index of the choice, for `enum class` fields whose
    // enumerators are declared in the same order as the choices.
    size_t getChoice(const std::string& key, const std::string& def, const std::vector<std::string>& choices,
                     const char* doc);

    // For cross-checks between keys in Params: throws "origin: key: message (got VALUE)"
    // with the key's origin and effective value; origin "default" when no file set it.
    [[noreturn]] void fail(const std::string& key, const std::string& message) const;
    bool has(const std::string& key) const { return m_entries.count(key) != 0; }
    std::string origin(const std::string& key) const; // "file:line", "--set" or "default"
    // Layer of a present key (higher wins); -1 when absent.
    int layerOf(const std::string& key) const;
    // Of two keys that contradict each other, the one written last (a on a tie):
    // the one the user most likely just changed, so the one an error should name.
    const std::string& later(const std::string& a, const std::string& b) const
    {
        return layerOf(b) > layerOf(a) ? b : a;
    }

    // Throws InputError listing every present key that no getter read.
    void checkAllRead() const;

    // Every key the schema read, with its effective value; deterministic order
    // (tables in first-read order, keys in read order within a table).
    std::string resolvedToml() const;
    nlohmann::json resolvedJson() const;
    std::string documentation() const; // Markdown tables of all registered keys
    const std::vector<KeyInfo>& registeredKeys() const { return m_registry; }

private:
    struct Entry {
        Value value;
        std::string origin; // "file:line" or "--set"
        int layer = 0;
        bool read = false;
    };

    // chain: (canonical path, display path) of the files being loaded, for cycles.
    void loadFile(const std::string& path, std::vector<std::pair<std::string, std::string>>& chain);
    void put(const std::string& key, Entry e);
    const Entry* lookup(const std::string& key);
    KeyInfo& registerKey(const std::string& key, const std::string& type, const Value& def, const std::string& range,
                         const char* doc);
    [[noreturn]] void failValue(const std::string& key, const Entry& e, const std::string& message) const;

    std::map<std::string, Entry> m_entries;
    std::vector<KeyInfo> m_registry;
    std::map<std::string, size_t> m_registryIndex;
    int m_nextLayer = 0;
    std::vector<std::string> m_loadedFiles;
};

} // namespace grug
