#include "sinterdem/io/toml_guard.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

#include <fmt/format.h>

#include "sinterdem/core/error.hpp"

namespace sdem {

// The first code point that toml++ 3.3.0 (Debian 12) cannot be given safely: its whitespace
// test reaches __builtin_unreachable for most non-ASCII code points (upstream issues #190 and
// #295), which is undefined behaviour. It runs that test on every character it meets outside
// strings and comments (including those of a malformed value such as 3"é", which it scans to the
// next space, comma or bracket), on the character after a backslash in a string, and on the first
// one after a line-ending backslash in a multi-line string. Valid TOML has non-ASCII characters
// only inside strings and comments, so only the last case (legal but rare) loses anything. A
// quote opens a string only where toml++ starts one: where a key or a value begins. Returns
// {line, message}; line 0: none.
std::pair<int, std::string> unsafe_code_point(std::string_view text) {
    enum class Str { None, Comment, Basic, MultiBasic, Literal, MultiLiteral } str = Str::None;
    // Outside strings: what may come next at the current nesting level.
    enum class Next { Key, Value, After } next = Next::Key, after_string = Next::Key;
    std::vector<char> nesting;  // '[' arrays, '{' inline tables
    bool token = false;         // inside a bare value (number, date, boolean, or something malformed)
    bool line_start = true;     // at a top-level line's first non-blank character
    auto line = [&](std::size_t i) {
        return 1 + static_cast<int>(
                       std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n'));
    };
    auto code_point = [&](std::size_t i) {
        // Decoded leniently: only for the message.
        const auto b = [&](std::size_t k) {
            return k < text.size() ? static_cast<unsigned char>(text[k]) : 0u;
        };
        unsigned c = b(i);
        int extra = c >= 0xF0 ? 3 : c >= 0xE0 ? 2 : c >= 0xC0 ? 1 : 0;
        c &= extra == 3 ? 0x07u : extra == 2 ? 0x0Fu : extra == 1 ? 0x1Fu : 0xFFu;
        for (int k = 1; k <= extra; ++k) c = (c << 6) | (b(i + static_cast<std::size_t>(k)) & 0x3Fu);
        return fmt::format("U+{:04X}", c);
    };
    auto starts = [&](std::size_t i, std::string_view s) { return text.substr(i, s.size()) == s; };
    auto non_ascii = [&](std::size_t i) {
        return i < text.size() && static_cast<unsigned char>(text[i]) >= 0x80;
    };
    auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
    auto close = [&](char open) {
        if (!nesting.empty() && nesting.back() == open) nesting.pop_back();
        next = Next::After;
    };
    for (std::size_t i = starts(0, "\xEF\xBB\xBF") ? 3 : 0; i < text.size();
         ++i) {  // a byte-order mark is fine
        const char ch = text[i];
        switch (str) {
            case Str::None: {
                if (non_ascii(i))
                    return {line(i),
                            fmt::format("the character {} is only allowed inside strings and comments",
                                        code_point(i))};
                if (token) {
                    if (!blank(ch) && std::string_view("]},#").find(ch) == std::string_view::npos) break;
                    token = false;  // the terminator itself is handled below
                    next = Next::After;
                }
                if (ch == '\n') {
                    if (nesting.empty()) {
                        next = Next::Key;
                        line_start = true;
                    }
                    break;
                }
                if (blank(ch)) break;
                const bool at_line_start = line_start;
                line_start = false;
                if (ch == '#') {
                    str = Str::Comment;
                } else if ((ch == '"' || ch == '\'') && next != Next::After) {
                    after_string = next == Next::Value ? Next::After : Next::Key;
                    const bool multi = starts(i, ch == '"' ? "\"\"\"" : "'''");
                    str = ch == '"' ? (multi ? Str::MultiBasic : Str::Basic)
                                    : (multi ? Str::MultiLiteral : Str::Literal);
                    if (multi) i += 2;
                } else if (next == Next::Key) {
                    if (ch == '=')
                        next = Next::Value;
                    else if (ch == ']' && nesting.empty() && !at_line_start)
                        next = Next::After;  // a header's end
                    else if (ch == '}')
                        close('{');
                } else if (next == Next::Value) {
                    if (ch == '[')
                        nesting.push_back('[');
                    else if (ch == '{') {
                        nesting.push_back('{');
                        next = Next::Key;
                    } else if (ch == ']')
                        close('[');
                    else if (ch == '}')
                        close('{');
                    else if (ch != ',')
                        token = true;
                } else {  // after a value
                    if (ch == ',' && !nesting.empty())
                        next = nesting.back() == '[' ? Next::Value : Next::Key;
                    else if (ch == ']')
                        close('[');
                    else if (ch == '}')
                        close('{');
                }
                break;
            }
            case Str::Comment:
                if (ch == '\n') {
                    str = Str::None;
                    if (nesting.empty()) {
                        next = Next::Key;
                        line_start = true;
                    }
                }
                break;
            case Str::Basic:
            case Str::MultiBasic:
                if (ch == '\\') {
                    if (non_ascii(i + 1))
                        return {line(i),
                                fmt::format("expected an escape sequence such as \\n or \\u00E9 after the "
                                            "backslash, got the character {}",
                                            code_point(i + 1))};
                    if (str == Str::MultiBasic && i + 1 < text.size() && blank(text[i + 1])) {
                        std::size_t k = i + 1;  // a line-ending backslash: blanks and newlines are skipped
                        while (k < text.size() && blank(text[k])) ++k;
                        if (non_ascii(k))
                            return {
                                line(k),
                                fmt::format("the character {} directly after a line-ending backslash in a "
                                            "multi-line string is not supported; write it as an escape "
                                            "(\\u...) or on the line of the backslash",
                                            code_point(k))};
                        i = k - 1;
                    } else if (i + 1 < text.size() && text[i + 1] != '\n') {
                        ++i;  // the escaped character
                    }
                } else if (str == Str::Basic && (ch == '"' || ch == '\n')) {
                    str = Str::None;
                    next = after_string;
                    if (ch == '\n') --i;  // an unterminated string: the newline ends the line as well
                } else if (str == Str::MultiBasic && starts(i, "\"\"\"")) {
                    i += 2;
                    while (i + 1 < text.size() && text[i + 1] == '"')
                        ++i;  // up to two quotes end the content
                    str = Str::None;
                    next = after_string;
                }
                break;
            case Str::Literal:
                if (ch == '\'' || ch == '\n') {
                    str = Str::None;
                    next = after_string;
                    if (ch == '\n') --i;
                }
                break;
            case Str::MultiLiteral:
                if (starts(i, "'''")) {
                    i += 2;
                    while (i + 1 < text.size() && text[i + 1] == '\'') ++i;
                    str = Str::None;
                    next = after_string;
                }
                break;
        }
    }
    return {0, {}};
}

toml::table parse_toml(std::string_view text, const std::string& path) {
    if (auto [line, problem] = unsafe_code_point(text); line > 0)
        throw InputError(input_error_message(path, line, "", "TOML syntax error: " + problem));
    try {
        return toml::parse(text, std::string_view(path));
    } catch (const toml::parse_error& e) {
        throw InputError(input_error_message(path, static_cast<int>(e.source().begin.line), "",
                                             fmt::format("TOML syntax error: {}", e.description())));
    }
}

}  // namespace sdem
