// Design-space sweep specs: a TOML file naming a base experiment config, axes
// of config-key values, how the axes combine (product or zip), constraints that
// drop invalid points, and fixed overrides. This part only parses, expands and
// validates; SweepCommand runs the points. Kept free of process spawning so the
// expansion can be unit-tested.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace grug {

struct SweepAxis {
    std::string key;
    // Each value as TOML text (what `--set key=TEXT` takes) and as shown in
    // listings and results.csv (strings without quotes).
    std::vector<std::string> toml, display;
    int line = 0;
};

// "lhs OP rhs": each side a config key, a number, or log2(key|number).
struct SweepConstraint {
    struct Operand {
        bool isKey = false;
        bool log2 = false;
        std::string key;
        double number = 0;
    };
    std::string text;
    Operand lhs, rhs;
    std::string op; // <, <=, >, >=, ==, !=
    int line = 0;
};

struct SweepPoint {
    std::string id; // hex64 FNV-1a of the canonical override text + base content
    // Axis values in axis order (TOML text), then the [set] overrides.
    std::vector<std::pair<std::string, std::string>> overrides;
    std::vector<std::string> axisDisplay; // one per axis, for listings and CSV
    std::string buildKey;                 // scene + build.* values: points sharing it share a memory image
};

struct SweepSpec {
    enum class Combine { Product, Zip };
    std::string file;        // the spec file as given
    std::string baseFile;    // resolved relative to the spec's folder
    std::string baseContent; // hashed into every point id
    Combine combine = Combine::Product;
    std::vector<SweepAxis> axes;
    std::vector<SweepConstraint> constraints;
    std::vector<std::pair<std::string, std::string>> sets; // [set]: key, TOML text
    std::vector<int> setLines;                             // line of each [set] entry

    // Parses and checks the spec; InputError "file:line: key: message".
    static SweepSpec fromFile(const std::string& path);

    // The points in expansion order (product: last axis fastest), constraints
    // applied, each validated as a run would validate it (Config from base +
    // overrides, Params::fromConfig, checkAllRead). Every invalid point is
    // reported in one InputError, so a bad axis value shows up before anything runs.
    std::vector<SweepPoint> expand() const;
};

// Value i of a linear float range: from + i * step rounded to the fewest decimals
// within 1e-9 steps of it, so a range 0.1, 0.2, ... gives 0.3, not 0.30000000000000004.
double rangeValue(double from, double step, int64_t i);

// Canonical text of a point's overrides (keys sorted, "key=value\n" each); the
// id hashes it together with the base config's content.
std::string canonicalOverrides(const std::vector<std::pair<std::string, std::string>>& overrides);

} // namespace grug
