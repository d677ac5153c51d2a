// TOML text is screened before toml++ 3.3 parses it (TomlText.h): fuzz_config found
// that a non-ASCII character outside strings and comments, or after a backslash in a
// multi-line basic string, makes toml++ reach __builtin_unreachable. Those are refused
// with file:line:column; every other use of non-ASCII text still parses.
#include <fstream>

#include <gtest/gtest.h>

#include "Config.h"
#include "Params.h"
#include "SweepSpec.h"
#include "TestSupport.h"
#include "TomlText.h"
#include "geometry/Error.h"

using namespace grug;

namespace {

std::string writeFile(const std::string& dir, const std::string& name, const std::string& text)
{
    const std::string p = dir + "/" + name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
}

std::string loadError(const std::string& path)
{
    try {
        Config c;
        c.load(path);
        return "";
    } catch (const InputError& e) {
        return e.what();
    }
}

const std::string kSection = "\xC2\xA7"; // U+00A7, in the range toml++ 3.3 mishandles

} // namespace

TEST(TomlText, RefusesWhatTomlPlusPlusCannotParse)
{
    const std::vector<std::pair<std::string, std::pair<int, int>>> bad = {
        {"\xC3\xA9 = 1\n", {1, 1}},                           // a key with an accent
        {"a = 1 " + kSection + "\n", {1, 7}},                 // after a value
        {"[t" + kSection + "]\n", {1, 3}},                    // in a table name
        {"x = 1\na." + kSection + " = 2\n", {2, 3}},          // in a dotted key
        {"\xEF\xBB\xAFRAM = 1\n", {1, 1}},                    // fuzz_config's input: U+FEEF first
        {"a = \"\"\"\\\n  " + kSection + "\"\"\"\n", {2, 3}}, // after a line-ending backslash
        {"a = \"\"\"x\\" + kSection + "\"\"\"\n", {1, 10}},   // escaped in a multi-line string
        {"a = \"\"\"x\"\"\"\"\"" + kSection + "\n", {1, 14}}, // after a closing run of five quotes
    };
    for (const auto& [text, where] : bad) {
        const TomlScreen s = screenTomlText(text);
        EXPECT_FALSE(s.ok) << text;
        EXPECT_EQ(std::make_pair(s.line, s.column), where) << text;
    }
}

TEST(TomlText, NonAsciiInStringsAndCommentsStillParses)
{
    const std::string dir = test::makeTempDir("toml_text");
    const std::string good = "# Gr\xC3\xB6\xC3\x9F"
                             "e " +
                             kSection +
                             "\n"
                             "[workload]\n"
                             "scene = \"sc\xC3\xA8ne " +
                             kSection + ".glb\" # " + kSection +
                             "\n"
                             "camera = \"\"\"\\\n  c" +
                             kSection +
                             "\"\"\"\n"
                             "rays_file = '''" +
                             kSection + "\n" + kSection + "'''\n";
    EXPECT_TRUE(screenTomlText(good).ok);
    Config c;
    c.load(writeFile(dir, "good.toml", good));
    const Params p = Params::fromConfig(c);
    EXPECT_EQ(p.workload.scene, "sc\xC3\xA8ne " + kSection + ".glb");
    EXPECT_EQ(p.workload.camera, "c" + kSection) << "a line-ending backslash before ASCII text";
    EXPECT_EQ(p.workload.raysFile, kSection + "\n" + kSection);
    EXPECT_TRUE(screenTomlText("\"k" + kSection + "\" = \"\"\"a\"b\"\"\"\n").ok) << "quoted keys, quotes inside";
}

TEST(TomlText, ConfigsSweepsAndSetValuesNameTheRefusedPlace)
{
    const std::string dir = test::makeTempDir("toml_text");
    const std::string cfg = writeFile(dir, "x.toml", "[core]\ncount = 4 " + kSection + "\n");
    EXPECT_EQ(loadError(cfg), cfg + ":2:11: TOML syntax error: a non-ASCII character outside a string or comment");
    const std::string spec = writeFile(dir, "s.toml", "base = \"x.toml\"\n\xC3\xA9 = 1\n");
    try {
        SweepSpec::fromFile(spec);
        FAIL() << "the sweep spec must be refused";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(spec + ":2:1: TOML syntax error", 0), 0u) << e.what();
    }
    Config c; // --set takes a value toml++ cannot parse as the string it is
    c.set("workload.scene", "\xC3\xA9.glb");
    EXPECT_EQ(Params::fromConfig(c).workload.scene, "\xC3\xA9.glb");
}
