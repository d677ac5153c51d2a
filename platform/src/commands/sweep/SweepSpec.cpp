#include "SweepSpec.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "Config.h"
#include "Params.h"
#include "TomlText.h"
#include "geometry/Error.h"
#include "geometry/Hash.h"

namespace fs = std::filesystem;

namespace grug {

namespace {

std::string formatDouble(double v)
{
    char buf[64];
    auto res = std::to_chars(buf, buf + sizeof buf, v);
    std::string s(buf, res.ptr);
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0"; // TOML floats must look like floats
    return s;
}

std::string quoteToml(const std::string& s)
{
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
    }
    return out + "\"";
}

struct Where {
    const std::string& file;
    std::string at(const toml::node& n) const { return file + ":" + std::to_string(n.source().begin.line); }
};

// A scalar TOML value as (TOML text, display text); false for tables and arrays.
bool scalarText(const toml::node& n, std::string& toml, std::string& display)
{
    if (auto* i = n.as_integer()) {
        toml = display = std::to_string(i->get());
    } else if (auto* d = n.as_floating_point()) {
        toml = display = formatDouble(d->get());
    } else if (auto* b = n.as_boolean()) {
        toml = display = b->get() ? "true" : "false";
    } else if (auto* s = n.as_string()) {
        display = s->get();
        toml = quoteToml(display);
    } else {
        return false;
    }
    return true;
}

double numberOf(const toml::node& n, const std::string& where, const std::string& key)
{
    if (auto* i = n.as_integer()) return double(i->get());
    if (auto* d = n.as_floating_point()) return d->get();
    throw InputError(where + ": " + key + ": must be a number");
}

void rejectUnknown(const toml::table& t, const std::set<std::string>& known, const Where& w, const std::string& prefix)
{
    for (auto&& [k, node] : t) {
        const std::string name(k.str());
        if (!known.count(name))
            throw InputError(w.at(node) + ": " + prefix + name + ": unknown key (expected one of: " + [&] {
                std::string s;
                for (const auto& x : known) s += (s.empty() ? "" : ", ") + x;
                return s;
            }() + ")");
    }
}

} // namespace

double rangeValue(double from, double step, int64_t i)
{
    // from + i * step carries the binary rounding of step (0.1 + 2 * 0.1 is
    // 0.30000000000000004): the value meant is the one with the fewest decimals
    // within a billionth of a step of it (0.3), which is also what the run is given.
    const double v = from + double(i) * step, tol = std::abs(step) * 1e-9;
    if (!(std::abs(v) < 1e15) || !(tol > 0)) return v;
    char buf[400];
    for (int decimals = 0; decimals <= 340; ++decimals) {
        std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
        const double d = std::strtod(buf, nullptr);
        if (std::abs(d - v) <= tol) return d == 0.0 ? 0.0 : d; // no "-0.0"
    }
    return v;
}

namespace {

SweepAxis parseAxis(const toml::table& t, const toml::node& self, const Where& w)
{
    rejectUnknown(t, {"key", "values", "range"}, w, "axis.");
    SweepAxis a;
    a.line = int(self.source().begin.line);
    const toml::node* key = t.get("key");
    if (!key || !key->as_string() || key->as_string()->get().empty())
        throw InputError((key ? w.at(*key) : w.at(self)) + ": axis.key: a config key (string) is required");
    a.key = key->as_string()->get();
    a.line = int(key->source().begin.line); // errors about the key's values point here
    const toml::node* values = t.get("values");
    const toml::node* range = t.get("range");
    if ((values != nullptr) == (range != nullptr))
        throw InputError(w.at(self) + ": axis " + a.key + ": give exactly one of values or range");
    if (values) {
        const toml::array* arr = values->as_array();
        if (!arr || arr->empty())
            throw InputError(w.at(*values) + ": axis " + a.key + ": values: must be a non-empty array");
        for (const toml::node& v : *arr) {
            std::string tt, d;
            if (!scalarText(v, tt, d))
                throw InputError(w.at(v) + ": axis " + a.key + ": values: each value must be a number, bool or string");
            a.toml.push_back(tt);
            a.display.push_back(d);
        }
        return a;
    }
    const toml::table* r = range->as_table();
    if (!r) throw InputError(w.at(*range) + ": axis " + a.key + ": range: must be a table {from, to, scale[, step]}");
    rejectUnknown(*r, {"from", "to", "scale", "step"}, w, "axis.range.");
    const toml::node* from = r->get("from");
    const toml::node* to = r->get("to");
    if (!from || !to) throw InputError(w.at(*range) + ": axis " + a.key + ": range: from and to are required");
    std::string scale = "linear";
    if (const toml::node* s = r->get("scale")) {
        if (!s->as_string() || (s->as_string()->get() != "pow2" && s->as_string()->get() != "linear"))
            throw InputError(w.at(*s) + ": axis " + a.key + ": range.scale: must be \"pow2\" or \"linear\"");
        scale = s->as_string()->get();
    }
    const double f = numberOf(*from, w.at(*from), "range.from"), e = numberOf(*to, w.at(*to), "range.to");
    if (e < f) throw InputError(w.at(*to) + ": axis " + a.key + ": range.to: must be >= from");
    auto push = [&](double v, bool integral) {
        const std::string s = integral ? std::to_string(int64_t(v)) : formatDouble(v);
        a.toml.push_back(s);
        a.display.push_back(s);
    };
    if (scale == "pow2") {
        if (r->get("step"))
            throw InputError(w.at(*r->get("step")) + ": axis " + a.key + ": range.step: only for linear");
        if (!from->as_integer() || !to->as_integer() || f < 1 || (int64_t(f) & (int64_t(f) - 1)) != 0)
            throw InputError(w.at(*from) + ": axis " + a.key +
                             ": range.from: pow2 needs an integer power of two and an integer to");
        for (int64_t v = int64_t(f); double(v) <= e; v *= 2) {
            push(double(v), true);
            if (a.toml.size() > 62 || v > std::numeric_limits<int64_t>::max() / 2) break; // 2^62 is the largest
        }
        return a;
    }
    const toml::node* step = r->get("step");
    if (!step) throw InputError(w.at(*range) + ": axis " + a.key + ": range.step: required for linear");
    const double st = numberOf(*step, w.at(*step), "range.step");
    if (!(st > 0)) throw InputError(w.at(*step) + ": axis " + a.key + ": range.step: must be > 0");
    const bool integral = from->as_integer() && to->as_integer() && step->as_integer();
    const double n = std::floor((e - f) / st + 1e-9) + 1;
    if (n > 100000) throw InputError(w.at(*step) + ": axis " + a.key + ": range: more than 100000 values");
    for (int64_t i = 0; i < int64_t(n); ++i) push(integral ? f + double(i) * st : rangeValue(f, st, i), integral);
    return a;
}

// A sweep whose constraints leave no point is a mistake (an empty results.csv says
// nothing): name every constraint and how many of the points it removes.
std::string noPointLeft(const std::string& file, size_t total, const std::vector<SweepConstraint>& constraints,
                        const std::vector<size_t>& removedBy)
{
    std::string msg = file + ": constraints.require removes every one of the " + std::to_string(total) +
                      " points of the axes; nothing would run:";
    for (size_t i = 0; i < constraints.size(); ++i)
        msg += "\n  " + file + ":" + std::to_string(constraints[i].line) + ": '" + constraints[i].text + "' removes " +
               std::to_string(removedBy[i]) + " of " + std::to_string(total);
    return msg + "\nloosen or remove a constraint (grugsim sweep SPEC --dry-run lists the points)";
}

SweepConstraint parseConstraint(const std::string& text, const std::string& where)
{
    static const std::string operand =
        R"((log2\(\s*([A-Za-z_][A-Za-z0-9_.]*|[-+]?[0-9.eE+-]+)\s*\)|[A-Za-z_][A-Za-z0-9_.]*|[-+]?[0-9][0-9.eE+-]*))";
    static const std::regex re("^\\s*" + operand + "\\s*(<=|>=|==|!=|<|>)\\s*" + operand + "\\s*$");
    std::smatch m;
    if (!std::regex_match(text, m, re))
        throw InputError(where + ": constraints.require: unsupported expression '" + text +
                         "' (supported: A OP B with OP one of < <= > >= == !=, A and B a config key, a number or "
                         "log2(key|number))");
    auto side = [&](const std::string& whole, const std::string& inner) {
        SweepConstraint::Operand o;
        std::string x = whole;
        if (!inner.empty()) {
            o.log2 = true;
            x = inner;
        }
        if (std::isalpha(static_cast<unsigned char>(x[0])) || x[0] == '_') {
            o.isKey = true;
            o.key = x;
        } else {
            char* end = nullptr;
            o.number = std::strtod(x.c_str(), &end);
            if (!end || *end != '\0')
                throw InputError(where + ": constraints.require: '" + x + "' is not a number in '" + text + "'");
        }
        return o;
    };
    SweepConstraint c;
    c.text = text;
    c.lhs = side(m[1].str(), m[2].str());
    c.op = m[3].str();
    c.rhs = side(m[4].str(), m[5].str());
    return c;
}

// Number of a TOML value text; false for strings and arrays.
bool numberOfText(const std::string& t, double& out)
{
    if (t == "true" || t == "false") {
        out = t == "true" ? 1 : 0;
        return true;
    }
    char* end = nullptr;
    out = std::strtod(t.c_str(), &end);
    return !t.empty() && end && *end == '\0';
}

bool compare(double a, const std::string& op, double b)
{
    if (op == "<") return a < b;
    if (op == "<=") return a <= b;
    if (op == ">") return a > b;
    if (op == ">=") return a >= b;
    if (op == "==") return a == b;
    return a != b;
}

} // namespace

std::string canonicalOverrides(const std::vector<std::pair<std::string, std::string>>& overrides)
{
    std::vector<std::pair<std::string, std::string>> sorted = overrides;
    std::sort(sorted.begin(), sorted.end());
    std::string s;
    for (const auto& [k, v] : sorted) s += k + "=" + v + "\n";
    return s;
}

namespace {

// [[axis]]: at least one, each key once; with combine = "zip", all of one length.
void parseAxes(const toml::table& tbl, SweepSpec& s, const Where& w, std::set<std::string>& seen)
{
    const toml::node* axes = tbl.get("axis");
    if (!axes) throw InputError(s.file + ":1: axis: at least one [[axis]] is required");
    const toml::array* arr = axes->as_array();
    if (!arr || arr->empty()) throw InputError(w.at(*axes) + ": axis: must be an array of tables ([[axis]])");
    for (const toml::node& n : *arr) {
        const toml::table* t = n.as_table();
        if (!t) throw InputError(w.at(n) + ": axis: must be an array of tables ([[axis]])");
        SweepAxis a = parseAxis(*t, n, w);
        if (!seen.insert(a.key).second) throw InputError(w.at(n) + ": axis " + a.key + ": the key has two axes");
        s.axes.push_back(std::move(a));
    }
    if (s.combine == SweepSpec::Combine::Zip)
        for (const SweepAxis& a : s.axes)
            if (a.toml.size() != s.axes[0].toml.size())
                throw InputError(s.file + ":" + std::to_string(a.line) + ": axis " + a.key +
                                 ": combine = \"zip\" needs " + "axes of equal length (" +
                                 std::to_string(a.toml.size()) + " values, first axis has " +
                                 std::to_string(s.axes[0].toml.size()) + ")");
}

// [constraints] require = ["expr", ...].
void parseConstraints(const toml::table& tbl, SweepSpec& s, const Where& w)
{
    const toml::node* c = tbl.get("constraints");
    if (!c) return;
    const toml::table* ct = c->as_table();
    if (!ct) throw InputError(w.at(*c) + ": constraints: must be a table");
    rejectUnknown(*ct, {"require"}, w, "constraints.");
    const toml::node* req = ct->get("require");
    if (!req) return;
    const toml::array* ra = req->as_array();
    if (!ra) throw InputError(w.at(*req) + ": constraints.require: must be an array of strings");
    for (const toml::node& e : *ra) {
        if (!e.as_string()) throw InputError(w.at(e) + ": constraints.require: must be an array of strings");
        SweepConstraint k = parseConstraint(e.as_string()->get(), w.at(e));
        k.line = int(e.source().begin.line);
        s.constraints.push_back(std::move(k));
    }
}

// [set] "key" = value: keys every point sets, none of them an axis.
void parseSets(const toml::table& tbl, SweepSpec& s, const Where& w, const std::set<std::string>& axisKeys)
{
    const toml::node* st = tbl.get("set");
    if (!st) return;
    const toml::table* t = st->as_table();
    if (!t) throw InputError(w.at(*st) + ": set: must be a table of \"key\" = value");
    for (auto&& [k, node] : *t) {
        const std::string key(k.str());
        std::string tt, d;
        if (!scalarText(node, tt, d))
            throw InputError(w.at(node) + ": set." + key +
                             ": must be a number, bool or string (quote dotted keys: \"run.mode\" = ...)");
        if (axisKeys.count(key)) throw InputError(w.at(node) + ": set." + key + ": the key is also an axis");
        s.sets.push_back({key, tt});
        s.setLines.push_back(int(node.source().begin.line));
    }
}

} // namespace

SweepSpec SweepSpec::fromFile(const std::string& path)
{
    const toml::table tbl = parseTomlFile(path, "sweep spec");
    SweepSpec s;
    s.file = path;
    const Where w{s.file};
    rejectUnknown(tbl, {"base", "combine", "axis", "constraints", "set"}, w, "");

    const toml::node* base = tbl.get("base");
    if (!base || !base->as_string()) throw InputError(path + ":1: base: a base config path (string) is required");
    s.baseFile = (fs::path(path).parent_path() / base->as_string()->get()).lexically_normal().string();
    std::error_code ec;
    if (s.baseFile.empty() || !fs::is_regular_file(s.baseFile, ec))
        throw InputError(w.at(*base) + ": base: file not found (looked for " + s.baseFile + ")");
    {
        std::ifstream f(s.baseFile, std::ios::binary);
        std::ostringstream ss;
        ss << f.rdbuf();
        s.baseContent = ss.str();
    }
    if (const toml::node* c = tbl.get("combine")) {
        const auto* cs = c->as_string();
        if (!cs || (cs->get() != "product" && cs->get() != "zip"))
            throw InputError(w.at(*c) + ": combine: must be \"product\" or \"zip\"");
        s.combine = cs->get() == "zip" ? Combine::Zip : Combine::Product;
    }
    std::set<std::string> seen;
    parseAxes(tbl, s, w, seen);
    parseConstraints(tbl, s, w);
    parseSets(tbl, s, w, seen);
    return s;
}

namespace {

// Index tuples in expansion order.
std::vector<std::vector<size_t>> indexTuples(const SweepSpec& s)
{
    std::vector<std::vector<size_t>> tuples;
    if (s.combine == SweepSpec::Combine::Zip) {
        for (size_t i = 0; i < s.axes[0].toml.size(); ++i) tuples.push_back(std::vector<size_t>(s.axes.size(), i));
        return tuples;
    }
    // A product past kMaxPoints is refused before it is formed (and before it overflows).
    constexpr size_t kMaxPoints = 1000000;
    size_t total = 1;
    for (const SweepAxis& a : s.axes) {
        if (a.toml.size() > kMaxPoints / total)
            throw InputError(s.file + ":" + std::to_string(a.line) + ": axis " + a.key + ": the product of the axes " +
                             "exceeds " + std::to_string(kMaxPoints) + " points; split the sweep");
        total *= a.toml.size();
    }
    for (size_t n = 0; n < total; ++n) {
        std::vector<size_t> idx(s.axes.size());
        size_t r = n;
        for (size_t d = s.axes.size(); d-- > 0;) { // last axis fastest
            idx[d] = r % s.axes[d].toml.size();
            r /= s.axes[d].toml.size();
        }
        tuples.push_back(idx);
    }
    return tuples;
}

// Values of keys no axis sets, for constraints: the base config with [set].
std::map<std::string, std::string> baseValues(const SweepSpec& s)
{
    std::map<std::string, std::string> values;
    if (s.constraints.empty()) return values;
    Config c;
    c.load(s.baseFile);
    for (const auto& [k, v] : s.sets) c.set(k, v);
    try {
        (void)Params::fromConfig(c);
    } catch (const InputError& e) {
        throw InputError(s.file + ": base config with [set] is invalid: " + e.what());
    }
    for (const Config::KeyInfo& k : c.registeredKeys()) values[k.key] = k.effective.toml();
    return values;
}

// Config names overrides "--set"; the user wrote them in the spec, so name the
// spec line of the axis or [set] entry instead.
std::string specOrigin(const SweepSpec& s, const std::string& msg)
{
    for (size_t a = 0; a < s.axes.size() + s.sets.size(); ++a) {
        const std::string& key = a < s.axes.size() ? s.axes[a].key : s.sets[a - s.axes.size()].first;
        const int line = a < s.axes.size() ? s.axes[a].line : s.setLines[a - s.axes.size()];
        const std::string where = s.file + ":" + std::to_string(line) + ": ";
        if (msg.rfind("--set: " + key + ":", 0) == 0) return where + msg.substr(7);
        if (msg.find("unknown key '" + key + "'") != std::string::npos && msg.rfind("--set: ", 0) == 0)
            return where + msg.substr(7);
    }
    return msg;
}

// Whether the point passes every constraint; counts each failed one in removedBy.
bool passesConstraints(const SweepSpec& s, const SweepPoint& p, const std::map<std::string, std::string>& base,
                       std::vector<size_t>& removedBy)
{
    bool keep = true;
    for (const SweepConstraint& c : s.constraints) {
        auto value = [&](const SweepConstraint::Operand& o) {
            double v = o.number;
            if (o.isKey) {
                std::string text;
                for (const auto& [k, x] : p.overrides)
                    if (k == o.key) text = x;
                if (text.empty()) {
                    auto it = base.find(o.key);
                    if (it == base.end())
                        throw InputError(s.file + ":" + std::to_string(c.line) + ": constraints.require: " + o.key +
                                         ": not a config key");
                    text = it->second;
                }
                if (!numberOfText(text, v))
                    throw InputError(s.file + ":" + std::to_string(c.line) + ": constraints.require: " + o.key +
                                     ": not a number (got " + text + ")");
            }
            return o.log2 ? std::log2(v) : v;
        };
        const bool ok = compare(value(c.lhs), c.op, value(c.rhs));
        removedBy[size_t(&c - s.constraints.data())] += !ok;
        keep = keep && ok;
    }
    return keep;
}

// The validation a run does, so a bad value fails at expansion for every point at
// once. Sets the point's build key and its id: the hash of the resolved config (every
// key, after includes and overrides), so editing an included file makes the points
// new, not stale. Throws InputError for an invalid point.
void resolvePoint(const SweepSpec& s, SweepPoint& p)
{
    Config c;
    c.load(s.baseFile);
    for (const auto& [k, v] : p.overrides) c.set(k, v);
    (void)Params::fromConfig(c);
    c.checkAllRead();
    std::string bk, resolved;
    for (const Config::KeyInfo& k : c.registeredKeys()) {
        const std::string kv = k.key + "=" + k.effective.toml() + ";";
        resolved += kv;
        if (k.key.rfind("build.", 0) == 0 || k.key == "workload.scene") bk += kv;
    }
    p.buildKey = bk;
    Fnv1a h;
    h.add(std::string("grugsim sweep point v2"));
    h.add(resolved);
    p.id = hex64(h.value());
}

} // namespace

std::vector<SweepPoint> SweepSpec::expand() const
{
    const std::vector<std::vector<size_t>> tuples = indexTuples(*this);
    const std::map<std::string, std::string> base = baseValues(*this);
    std::vector<SweepPoint> points;
    std::vector<std::string> errors;
    std::map<std::string, size_t> ids, sameOverrides;
    std::vector<size_t> removedBy(constraints.size(), 0);
    for (const auto& t : tuples) {
        SweepPoint p;
        for (size_t a = 0; a < axes.size(); ++a) {
            p.overrides.push_back({axes[a].key, axes[a].toml[t[a]]});
            p.axisDisplay.push_back(axes[a].display[t[a]]);
        }
        for (const auto& kv : sets) p.overrides.push_back(kv);
        if (!passesConstraints(*this, p, base, removedBy)) continue;

        std::string shown;
        for (const auto& [k, v] : p.overrides) shown += " " + k + "=" + v;
        const std::string canon = canonicalOverrides(p.overrides);
        if (auto it = sameOverrides.find(canon); it != sameOverrides.end()) {
            errors.push_back("point" + shown + ": same overrides as point " + std::to_string(it->second + 1));
            continue;
        }
        sameOverrides[canon] = points.size();
        {
            // Until resolved: an id from the overrides and the base file.
            Fnv1a h;
            h.add(canon);
            h.add(baseContent);
            p.id = hex64(h.value());
        }
        try {
            resolvePoint(*this, p);
            if (auto it = ids.find(p.id); it != ids.end()) {
                errors.push_back("point" + shown + ": resolves to the same config as point " +
                                 std::to_string(it->second + 1));
                continue;
            }
            ids[p.id] = points.size();
        } catch (const InputError& e) {
            errors.push_back("point " + p.id + shown + ": " + specOrigin(*this, e.what()));
        }
        points.push_back(std::move(p));
    }
    if (points.empty() && errors.empty()) throw InputError(noPointLeft(file, tuples.size(), constraints, removedBy));
    if (!errors.empty()) {
        std::string msg = file + ": " + std::to_string(errors.size()) + " invalid point(s):";
        for (const auto& e : errors) msg += "\n  " + e;
        throw InputError(msg);
    }
    return points;
}

} // namespace grug
