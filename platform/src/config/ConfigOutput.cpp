// Config: what it reports back: unknown keys, the resolved configuration as
// TOML and JSON, and the Markdown key reference (configs/README.md).
#include "Config.h"

#include <algorithm>
#include <sstream>

#include "geometry/Error.h"

namespace grug {

namespace {

size_t editDistance(const std::string& a, const std::string& b)
{
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string tableOf(const std::string& key)
{
    const size_t dot = key.rfind('.');
    return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

std::string leafOf(const std::string& key)
{
    const size_t dot = key.rfind('.');
    return dot == std::string::npos ? key : key.substr(dot + 1);
}

// Registered keys grouped by table, tables in order of their first key, so each
// TOML header appears once; top-level keys (table "") come first as TOML demands.
std::vector<std::pair<std::string, std::vector<const Config::KeyInfo*>>>
byTable(const std::vector<Config::KeyInfo>& keys)
{
    std::vector<std::pair<std::string, std::vector<const Config::KeyInfo*>>> groups;
    for (const Config::KeyInfo& k : keys) {
        const std::string t = tableOf(k.key);
        auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == t; });
        if (it == groups.end()) {
            groups.emplace_back(t, std::vector<const Config::KeyInfo*>{});
            it = groups.end() - 1;
        }
        it->second.push_back(&k);
    }
    std::stable_partition(groups.begin(), groups.end(), [](const auto& g) { return g.first.empty(); });
    return groups;
}

nlohmann::json jsonOf(const Config::Value& v)
{
    switch (v.kind) {
    case Config::Value::Kind::Int:
        return v.i;
    case Config::Value::Kind::Double:
        return v.d;
    case Config::Value::Kind::Bool:
        return v.b;
    case Config::Value::Kind::String:
    case Config::Value::Kind::Other:
        return v.s;
    case Config::Value::Kind::None:
        break;
    }
    return nullptr;
}

std::string markdownCell(const std::string& s)
{
    std::string out;
    for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
    return out;
}

} // namespace

void Config::checkAllRead() const
{
    std::string msg;
    for (const auto& [key, e] : m_entries) {
        if (e.read) continue;
        if (!msg.empty()) msg += "\n";
        msg += e.origin + ": unknown key '" + key + "'";
        const KeyInfo* best = nullptr;
        size_t bestDist = 3;
        for (const KeyInfo& k : m_registry) {
            const size_t d = editDistance(key, k.key);
            if (d < bestDist) {
                bestDist = d;
                best = &k;
            }
        }
        if (best) msg += " (did you mean '" + best->key + "'?)";
    }
    if (!msg.empty()) throw InputError(msg);
}

std::string Config::resolvedToml() const
{
    std::ostringstream os;
    os << "# grugsim resolved configuration: every key the run read, with its effective value.\n";
    for (const auto& [table, keys] : byTable(m_registry)) {
        if (!table.empty()) os << "\n[" << table << "]\n";
        for (const KeyInfo* k : keys) os << leafOf(k->key) << " = " << k->effective.toml() << "\n";
    }
    return os.str();
}

nlohmann::json Config::resolvedJson() const
{
    nlohmann::json root = nlohmann::json::object();
    for (const KeyInfo& k : m_registry) {
        nlohmann::json* node = &root;
        std::string rest = k.key;
        for (size_t dot; (dot = rest.find('.')) != std::string::npos; rest = rest.substr(dot + 1))
            node = &(*node)[rest.substr(0, dot)];
        (*node)[rest] = jsonOf(k.effective);
    }
    return root;
}

std::string Config::documentation() const
{
    std::ostringstream os;
    for (const auto& [table, keys] : byTable(m_registry)) {
        os << "### " << (table.empty() ? std::string("top level") : "`[" + table + "]`") << "\n\n";
        os << "| key | type | default | range / choices | meaning |\n";
        os << "|---|---|---|---|---|\n";
        for (const KeyInfo* k : keys)
            os << "| `" << k->key << "` | " << k->type << " | `" << markdownCell(k->defaultToml) << "` | "
               << markdownCell(k->range) << " | " << markdownCell(k->doc) << " |\n";
        os << "\n";
    }
    return os.str();
}

} // namespace grug
