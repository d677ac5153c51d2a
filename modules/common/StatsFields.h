// Typed stats: a stats struct lists its fields once, and that one list writes its
// stats.json block (toJson) and reads it back (fromJson). No SystemC.
//
//   struct WaitReport {
//       uint64_t count = 0;
//       double meanNs = 0;
//       std::optional<Overlap> overlap;              // absent from the JSON when empty
//       template <class V> void fields(V& v) { v("count", count); v("mean_ns", meanNs); v("overlap", overlap); }
//   };
//
// fields() is one template for both directions: the writer only reads the members
// (toJson takes a const struct), the reader assigns them. Field types: bool, any
// integer (unsigned ones stay JSON unsigned, signed ones signed: a count prints as
// `8`), double (always a JSON float: `8.0`), std::string, std::vector<T>,
// std::map<std::string, T> (a JSON object keyed by name, e.g. by_region), a struct
// with fields(), std::optional<T> (absent when empty; v.nullable(key, x) writes null
// instead) and nlohmann::json (a block kept as JSON).
//
// fromJson is strict: a missing key, a wrong type or a negative value for an
// unsigned field throws StatsError naming the full path, e.g.
// "schemes.grug.timed.dram.latency.mean_ns: missing". Keys the struct does not list
// are ignored.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace grug::stats {

class StatsError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

namespace detail {

template <class T> struct IsVector : std::false_type {
};
template <class T, class A> struct IsVector<std::vector<T, A>> : std::true_type {
};
template <class T> struct IsMap : std::false_type {
};
template <class T, class C, class A> struct IsMap<std::map<std::string, T, C, A>> : std::true_type {
};
template <class T> struct IsOptional : std::false_type {
};
template <class T> struct IsOptional<std::optional<T>> : std::true_type {
};

inline std::string join(const std::string& path, const std::string& key)
{
    return path.empty() ? key : path + "." + key;
}

inline const char* typeName(const nlohmann::json& j)
{
    if (j.is_number_unsigned()) return "unsigned integer";
    if (j.is_number_integer()) return "integer";
    if (j.is_number_float()) return "float";
    return j.type_name();
}

[[noreturn]] inline void wrongType(const std::string& path, const char* want, const nlohmann::json& j)
{
    throw StatsError((path.empty() ? "(root)" : path) + ": expected " + want + ", found " + typeName(j));
}

template <class T> nlohmann::json write(const T& v);
template <class T> void read(const nlohmann::json& j, T& v, const std::string& path);

struct Writer {
    nlohmann::json& out;
    template <class T> void operator()(const char* key, const T& v)
    {
        if constexpr (IsOptional<T>::value) {
            if (v) out[key] = write(*v);
        } else {
            out[key] = write(v);
        }
    }
    template <class T> void nullable(const char* key, const std::optional<T>& v)
    {
        out[key] = v ? write(*v) : nlohmann::json(nullptr);
    }
};

struct Reader {
    const nlohmann::json& in;
    const std::string& path;
    template <class T> void operator()(const char* key, T& v)
    {
        const auto it = in.find(key);
        if constexpr (IsOptional<T>::value) {
            if (it == in.end()) {
                v.reset();
                return;
            }
            v.emplace();
            read(*it, *v, join(path, key));
        } else {
            if (it == in.end()) throw StatsError(join(path, key) + ": missing");
            read(*it, v, join(path, key));
        }
    }
    template <class T> void nullable(const char* key, std::optional<T>& v)
    {
        const auto it = in.find(key);
        if (it == in.end()) throw StatsError(join(path, key) + ": missing");
        if (it->is_null()) {
            v.reset();
            return;
        }
        v.emplace();
        read(*it, *v, join(path, key));
    }
};

template <class T> nlohmann::json write(const T& v)
{
    if constexpr (std::is_same_v<T, nlohmann::json>) {
        return v;
    } else if constexpr (std::is_same_v<T, bool>) {
        return nlohmann::json(v);
    } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
        return nlohmann::json(uint64_t(v));
    } else if constexpr (std::is_integral_v<T>) {
        return nlohmann::json(int64_t(v));
    } else if constexpr (std::is_floating_point_v<T>) {
        return nlohmann::json(double(v));
    } else if constexpr (std::is_same_v<T, std::string>) {
        return nlohmann::json(v);
    } else if constexpr (IsVector<T>::value) {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& e : v) a.push_back(write(e));
        return a;
    } else if constexpr (IsMap<T>::value) {
        nlohmann::json o = nlohmann::json::object();
        for (const auto& [k, e] : v) o[k] = write(e);
        return o;
    } else {
        nlohmann::json o = nlohmann::json::object();
        Writer w{o};
        const_cast<T&>(v).fields(w); // the writer only reads the members
        return o;
    }
}

template <class T> void read(const nlohmann::json& j, T& v, const std::string& path)
{
    if constexpr (std::is_same_v<T, nlohmann::json>) {
        v = j;
    } else if constexpr (std::is_same_v<T, bool>) {
        if (!j.is_boolean()) wrongType(path, "boolean", j);
        v = j.get<bool>();
    } else if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) {
        if (j.is_number_integer() && !j.is_number_unsigned() && j.get<int64_t>() < 0)
            throw StatsError(path + ": expected unsigned integer, found a negative value");
        if (!j.is_number_integer()) wrongType(path, "unsigned integer", j);
        const uint64_t x = j.get<uint64_t>();
        if (x > uint64_t(std::numeric_limits<T>::max())) throw StatsError(path + ": value out of range");
        v = T(x);
    } else if constexpr (std::is_integral_v<T>) {
        if (!j.is_number_integer()) wrongType(path, "integer", j);
        if (j.is_number_unsigned() && j.get<uint64_t>() > uint64_t(std::numeric_limits<T>::max()))
            throw StatsError(path + ": value out of range");
        const int64_t x = j.get<int64_t>();
        if (x < int64_t(std::numeric_limits<T>::min()) || x > int64_t(std::numeric_limits<T>::max()))
            throw StatsError(path + ": value out of range");
        v = T(x);
    } else if constexpr (std::is_floating_point_v<T>) {
        if (!j.is_number()) wrongType(path, "number", j);
        v = j.get<T>();
    } else if constexpr (std::is_same_v<T, std::string>) {
        if (!j.is_string()) wrongType(path, "string", j);
        v = j.get<std::string>();
    } else if constexpr (IsVector<T>::value) {
        if (!j.is_array()) wrongType(path, "array", j);
        v.clear();
        v.resize(j.size());
        for (size_t i = 0; i < j.size(); ++i) read(j[i], v[i], path + "[" + std::to_string(i) + "]");
    } else if constexpr (IsMap<T>::value) {
        if (!j.is_object()) wrongType(path, "object", j);
        v.clear();
        for (const auto& [k, e] : j.items()) read(e, v[k], join(path, k));
    } else {
        if (!j.is_object()) wrongType(path, "object", j);
        Reader r{j, path};
        v.fields(r);
    }
}

} // namespace detail

// The JSON of a stats struct (or any field type above).
template <class T> nlohmann::json toJson(const T& s)
{
    return detail::write(s);
}

// Reads a stats struct back; `path` names where j sits in its document (for errors).
template <class T> void fromJson(const nlohmann::json& j, T& s, const std::string& path = "")
{
    detail::read(j, s, path);
}

template <class T> T fromJson(const nlohmann::json& j, const std::string& path = "")
{
    T s{};
    detail::read(j, s, path);
    return s;
}

} // namespace grug::stats
