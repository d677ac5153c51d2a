#include "TomlText.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "geometry/Error.h"

namespace grug {

namespace {

class Screen {
public:
    explicit Screen(std::string_view t) : m_t(t) {}
    TomlScreen run();

private:
    enum class State { Outside, Comment, Basic, MlBasic, Literal, MlLiteral };
    bool at(std::string_view s) const { return m_t.substr(m_i, s.size()) == s; }
    void step(size_t n = 1)
    {
        for (size_t k = 0; k < n && m_i < m_t.size(); ++k, ++m_i) {
            if (m_t[m_i] == '\n') {
                ++m_line;
                m_col = 1;
            } else if ((static_cast<unsigned char>(m_t[m_i]) & 0xC0) != 0x80) {
                ++m_col; // a UTF-8 continuation byte is no new column
            }
        }
    }
    // A closing run of quotes: three, and up to two more that belong to the string.
    void closeMulti(char q)
    {
        size_t n = 0;
        while (m_i + n < m_t.size() && m_t[m_i + n] == q && n < 5) ++n;
        step(n);
        m_state = State::Outside;
    }
    bool nonAscii() const { return static_cast<unsigned char>(m_t[m_i]) >= 0x80; }
    TomlScreen refuse(const char* why) const { return {false, m_line, m_col, why}; }
    bool escapeInMultiLine(); // false: refused
    std::string_view m_t;
    size_t m_i = 0;
    int m_line = 1, m_col = 1;
    State m_state = State::Outside;
};

// After a backslash in a multi-line basic string: the escaped character, or a
// line-ending backslash's whitespace and line breaks, then the next character.
bool Screen::escapeInMultiLine()
{
    step(); // the backslash
    if (m_i >= m_t.size()) return true;
    const char c = m_t[m_i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
        while (m_i < m_t.size() && (m_t[m_i] == ' ' || m_t[m_i] == '\t' || m_t[m_i] == '\r' || m_t[m_i] == '\n'))
            step();
        return m_i >= m_t.size() || !nonAscii();
    }
    if (nonAscii()) return false;
    step();
    return true;
}

TomlScreen Screen::run()
{
    while (m_i < m_t.size()) {
        const char c = m_t[m_i];
        switch (m_state) {
        case State::Outside:
            if (nonAscii()) return refuse("a non-ASCII character outside a string or comment");
            if (c == '#')
                m_state = State::Comment;
            else if (at("\"\"\"")) {
                step(3);
                m_state = State::MlBasic;
                continue;
            } else if (c == '"')
                m_state = State::Basic;
            else if (at("'''")) {
                step(3);
                m_state = State::MlLiteral;
                continue;
            } else if (c == '\'')
                m_state = State::Literal;
            break;
        case State::Comment:
            if (c == '\n') m_state = State::Outside;
            break;
        case State::Basic:
            if (c == '\\')
                step(); // the escaped byte is the string's
            else if (c == '"' || c == '\n')
                m_state = State::Outside;
            break;
        case State::Literal:
            if (c == '\'' || c == '\n') m_state = State::Outside;
            break;
        case State::MlBasic:
            if (at("\"\"\"")) {
                closeMulti('"');
                continue;
            }
            if (c == '\\') {
                if (!escapeInMultiLine())
                    return refuse("a non-ASCII character after a backslash in a multi-line string "
                                  "(toml++ 3.3 cannot parse it; write the character without the backslash)");
                continue;
            }
            break;
        case State::MlLiteral:
            if (at("'''")) {
                closeMulti('\'');
                continue;
            }
            break;
        }
        step();
    }
    return {};
}

} // namespace

TomlScreen screenTomlText(std::string_view text)
{
    return Screen(text).run();
}

std::string readTomlFile(const std::string& path, const std::string& what)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open " + what);
    std::ostringstream s;
    s << f.rdbuf();
    const TomlScreen sc = screenTomlText(s.str());
    if (!sc.ok)
        throw InputError(path + ":" + std::to_string(sc.line) + ":" + std::to_string(sc.column) +
                         ": TOML syntax error: " + sc.message);
    return s.str();
}

toml::table parseTomlFile(const std::string& path, const std::string& what)
{
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": cannot open " + what);
    const std::string text = readTomlFile(path, what);
    try {
        return toml::parse(text, path);
    } catch (const toml::parse_error& e) {
        throw InputError(path + ":" + std::to_string(e.source().begin.line) + ":" +
                         std::to_string(e.source().begin.column) +
                         ": TOML syntax error: " + std::string(e.description()));
    }
}

} // namespace grug
