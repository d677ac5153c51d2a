// The TOML text grugsim hands to toml++, screened first. toml++ 3.3.0 (Debian 12's
// libtomlplusplus) reaches __builtin_unreachable (undefined behaviour) when it asks
// whether certain non-ASCII characters are whitespace (U+00A1..U+0499, U+2C5E..U+3057,
// U+FB26..U+FF1F; upstream marzer/tomlplusplus#190 and #295, found here by fuzz_config):
// it does so for every character outside strings and comments (`é = 1`, `a = 1 §`) and,
// in a multi-line basic string, for the character after a backslash and after a
// line-ending backslash's whitespace. TOML allows no non-ASCII character outside
// strings and comments, so refusing those loses nothing; the backslash case refuses a
// rare valid string.
#pragma once

#include <string>
#include <string_view>

#include <toml++/toml.h>

namespace grug {

struct TomlScreen {
    bool ok = true;
    int line = 0, column = 0; // 1-based, of the refused character
    std::string message;
};

// Whether toml++ may parse `text`; when not, where and why.
TomlScreen screenTomlText(std::string_view text);

// The text of a TOML file, screened; throws InputError "path: cannot open ..." or
// "path:line:column: TOML syntax error: ..." (the form of toml++'s own errors).
std::string readTomlFile(const std::string& path, const std::string& what);

// A TOML file (`what`: "config file", "sweep spec"), read, screened and parsed; throws
// InputError "path: cannot open WHAT" (also for a folder) or
// "path:line:column: TOML syntax error: ...".
toml::table parseTomlFile(const std::string& path, const std::string& what);

} // namespace grug
