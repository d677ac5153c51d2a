// The modules' config structs declare their keys once, in describe()
// (modules/common/ConfigSchema.h). For every key each struct declares: setting it
// (alone, with --set) changes exactly that key's field of the struct the module
// receives from Params and no other, the schema documents the field's initialiser
// as the key's default, and DramConfig::validate() applies the declared ranges.
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "Config.h"
#include "Params.h"
#include "geometry/Error.h"

using namespace grug;

namespace {

// Every key of a struct with a value different from the field's current one
// (within its declared range), as TOML text.
class Alternatives {
public:
    explicit Alternatives(std::string prefix) : m_prefix(std::move(prefix)) {}
    std::vector<std::pair<std::string, std::string>> keys;

    template <class T> void count(const char* key, T& f, int64_t min, int64_t max, const char*)
    {
        const int64_t v = int64_t(f) < max ? int64_t(f) + 1 : int64_t(f) - 1;
        ASSERT_GE(v, min) << key;
        add(key, std::to_string(v));
    }
    template <class T> void pow2(const char* key, T& f, uint64_t, uint64_t max, const char*)
    {
        add(key, std::to_string(uint64_t(f) * 2 <= max ? uint64_t(f) * 2 : uint64_t(f) / 2));
    }
    void real(const char* key, double& f, double min, double max, const char*)
    {
        const double v = f == 0 ? (min + max) / 2 : (f * 1.5 <= max ? f * 1.5 : f / 2);
        std::ostringstream os;
        os.precision(17);
        os << v;
        add(key, os.str().find_first_of(".e") == std::string::npos ? os.str() + ".0" : os.str());
    }
    void scaled(const char* key, uint64_t& f, double scale, double min, double max, const char* doc)
    {
        double v = double(f) / scale;
        real(key, v, min, max, doc);
    }
    void flag(const char* key, bool& f, const char*) { add(key, f ? "false" : "true"); }
    void text(const char* key, std::string& f, const char*)
    {
        // The only text key of a module so far: a valid mapping other than the default.
        ASSERT_EQ(std::string(key), "address_mapping") << "give " << key << " an alternative value here";
        add(key, f == "rarocobabgch" ? "\"rarocobgbach\"" : "\"rarocobabgch\"");
    }
    template <class T> void choice(const char* key, T& f, Choices<T> options, const char*)
    {
        for (const auto& [name, value] : options)
            if (!(value == f)) return add(key, std::string("\"") + name + "\"");
        FAIL() << key << " has one choice";
    }
    template <class S> void table(const char* name, S& sub)
    {
        Alternatives inner(m_prefix + name + ".");
        sub.describe(inner);
        keys.insert(keys.end(), inner.keys.begin(), inner.keys.end());
    }

private:
    void add(const char* key, const std::string& value) { keys.emplace_back(m_prefix + key, value); }
    std::string m_prefix;
};

// Every field of a struct as text, by key.
class Snapshot {
public:
    explicit Snapshot(std::string prefix) : m_prefix(std::move(prefix)) {}
    std::map<std::string, std::string> values;

    template <class T> void count(const char* key, T& f, int64_t, int64_t, const char*) { put(key, f); }
    template <class T> void pow2(const char* key, T& f, uint64_t, uint64_t, const char*) { put(key, f); }
    void real(const char* key, double& f, double, double, const char*) { put(key, f); }
    void scaled(const char* key, uint64_t& f, double, double, double, const char*) { put(key, f); }
    void flag(const char* key, bool& f, const char*) { put(key, f); }
    void text(const char* key, std::string& f, const char*) { put(key, f); }
    template <class T> void choice(const char* key, T& f, Choices<T> options, const char*)
    {
        for (const auto& [name, value] : options)
            if (value == f) return put(key, name);
    }
    template <class S> void table(const char* name, S& sub)
    {
        Snapshot inner(m_prefix + name + ".");
        sub.describe(inner);
        values.insert(inner.values.begin(), inner.values.end());
    }

private:
    template <class T> void put(const char* key, const T& v)
    {
        std::ostringstream os;
        os.precision(17);
        os << v;
        values[m_prefix + key] = os.str();
    }
    std::string m_prefix;
};

// One module struct as Params holds it.
struct Module {
    std::string table;
    std::function<std::map<std::string, std::string>(Params&)> snapshot;
    std::function<Alternatives()> alternatives;
};

template <class S> Module module(const std::string& table, S& (*part)(Params&))
{
    Module m;
    m.table = table;
    m.snapshot = [table, part](Params& p) {
        Snapshot s(table + ".");
        part(p).describe(s);
        return s.values;
    };
    m.alternatives = [table] {
        S defaults;
        Alternatives a(table + ".");
        defaults.describe(a);
        return a;
    };
    return m;
}

std::vector<Module> modules()
{
    return {
        module<CoreConfig>("core", [](Params& p) -> CoreConfig& { return p.core; }),
        module<GrugUnitConfig>("grug_unit", [](Params& p) -> GrugUnitConfig& { return p.grugUnit; }),
        module<TableMemoryConfig>("table_memory", [](Params& p) -> TableMemoryConfig& { return p.table; }),
        module<InterconnectConfig>("interconnect", [](Params& p) -> InterconnectConfig& { return p.noc; }),
        module<DramConfig>("dram", [](Params& p) -> DramConfig& { return p.dram; }),
    };
}

} // namespace

TEST(ConfigSchema, EveryDeclaredKeyReachesExactlyItsOwnField)
{
    size_t checked = 0;
    for (const Module& m : modules()) {
        Config none;
        Params base = Params::fromConfig(none);
        const std::map<std::string, std::string> before = m.snapshot(base);
        const Alternatives alt = m.alternatives();
        ASSERT_EQ(alt.keys.size(), before.size()) << m.table;
        for (const auto& [key, value] : alt.keys) {
            Config c;
            c.set(key, value);
            Params p;
            try {
                p = Params::fromConfig(c);
                c.checkAllRead();
            } catch (const InputError& e) {
                ADD_FAILURE() << key << " = " << value << ": " << e.what();
                continue;
            }
            const std::map<std::string, std::string> after = m.snapshot(p);
            for (const auto& [k, v] : before) {
                if (k == key)
                    EXPECT_NE(after.at(k), v) << key << " = " << value << " did not reach its field";
                else
                    EXPECT_EQ(after.at(k), v) << key << " = " << value << " also changed " << k;
            }
            ++checked;
        }
    }
    EXPECT_GT(checked, 60u); // core 7, grug_unit 9, table_memory 4, interconnect 3, dram 41
}

TEST(ConfigSchema, TheDefaultIsTheFieldsInitialiser)
{
    Config c;
    Params::fromConfig(c);
    std::map<std::string, std::string> documented;
    for (const Config::KeyInfo& k : c.registeredKeys()) documented[k.key] = k.defaultToml;
    // A few of each kind, against the module structs' own initialisers.
    const DramConfig d;
    EXPECT_EQ(documented.at("dram.channels"), std::to_string(d.channels));
    EXPECT_EQ(documented.at("dram.t_rfc"), std::to_string(d.tRfc));
    EXPECT_EQ(documented.at("dram.scheduler"), "\"frfcfs\"");
    EXPECT_EQ(documented.at("dram.fixed_latency_ns"), "100.0");
    EXPECT_EQ(documented.at("dram.power.devices"), std::to_string(d.power.devices));
    EXPECT_EQ(documented.at("core.cycles_triangle"), std::to_string(CoreConfig{}.cyclesTriangle));
    EXPECT_EQ(documented.at("grug_unit.done_buffer_capacity"), std::to_string(GrugUnitConfig{}.doneBufferCapacity));
    EXPECT_EQ(documented.at("grug_unit.dda"), "\"cell\"");
    EXPECT_EQ(documented.at("table_memory.ports"), std::to_string(TableMemoryConfig{}.ports));
    EXPECT_EQ(documented.at("interconnect.arbitration"), "\"round_robin\"");
    EXPECT_EQ(documented.at("energy.grug_unit.pj_dda_group"), "10.0");
    EXPECT_EQ(EnergyParams{}.pjDdaGroup, 10.0);
}

TEST(ConfigSchema, DramValidateAppliesTheDeclaredRanges)
{
    const auto error = [](void (*mutate)(DramConfig&)) -> std::string {
        DramConfig c;
        mutate(c);
        try {
            c.validate();
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_EQ(error([](DramConfig&) {}), "");
    EXPECT_EQ(error([](DramConfig& c) { c.channels = 128; }),
              "dram.channels: must be a power of two in 1..64 (got 128)");
    EXPECT_EQ(error([](DramConfig& c) { c.tRcd = 0; }), "dram.t_rcd: must be in 1..1000000 (got 0)");
    EXPECT_EQ(error([](DramConfig& c) { c.power.vdd = 0; }), "dram.power.vdd: must be in 0.1..10 (got 0)");
    EXPECT_EQ(error([](DramConfig& c) { c.queueDepth = 70000; }), "dram.queue_depth: must be in 1..65536 (got 70000)");
}
