#include "xml_scan.h"

#include <cctype>

namespace hm::agent::xml {

namespace {

bool isNameChar(char c)
{
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.';
}

std::string decode(const std::string &s)
{
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (s[i] != '&') {
            out += s[i];
            continue;
        }
        static const std::pair<const char *, char> kEntities[] = {
            {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
        bool matched = false;
        for (const auto &[name, c] : kEntities) {
            const std::string n = name;
            if (s.compare(i, n.size(), n) == 0) {
                out += c;
                i += n.size() - 1;
                matched = true;
                break;
            }
        }
        if (!matched)
            out += '&';
    }
    return out;
}

int lineAt(const std::string &text, std::size_t pos, std::size_t &counted, int &line)
{
    for (; counted < pos && counted < text.size(); ++counted)
        if (text[counted] == '\n')
            ++line;
    return line;
}

} // namespace

bool looksLikeXml(const std::string &text)
{
    std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
        ++i;
    return i < text.size() && text[i] == '<';
}

std::optional<std::vector<Element>> scan(const std::string &text, std::string *error)
{
    auto fail = [&](const std::string &why, int line) -> std::optional<std::vector<Element>> {
        if (error)
            *error = "line " + std::to_string(line) + ": " + why;
        return std::nullopt;
    };
    std::vector<Element> elements;
    std::size_t counted = 0;
    int line = 1;
    std::size_t at = 0;
    while ((at = text.find('<', at)) != std::string::npos) {
        const int here = lineAt(text, at, counted, line);
        if (text.compare(at, 4, "<!--") == 0) {
            const std::size_t end = text.find("-->", at + 4);
            if (end == std::string::npos)
                return fail("unterminated comment", here);
            at = end + 3;
            continue;
        }
        if (text.compare(at, 2, "<?") == 0 || text.compare(at, 2, "<!") == 0 ||
            text.compare(at, 2, "</") == 0) {
            const std::size_t end = text.find('>', at);
            if (end == std::string::npos)
                return fail("unterminated tag", here);
            at = end + 1;
            continue;
        }
        Element e;
        e.line = here;
        std::size_t i = at + 1;
        while (i < text.size() && isNameChar(text[i]))
            e.name += text[i++];
        if (e.name.empty())
            return fail("a '<' that opens no element", here);
        for (;;) {
            while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
                ++i;
            if (i >= text.size())
                return fail("unterminated <" + e.name + ">", here);
            if (text[i] == '>' || text.compare(i, 2, "/>") == 0) {
                i += text[i] == '>' ? 1 : 2;
                break;
            }
            std::string name;
            while (i < text.size() && isNameChar(text[i]))
                name += text[i++];
            while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
                ++i;
            if (name.empty() || i >= text.size() || text[i] != '=')
                return fail("malformed attribute in <" + e.name + ">", here);
            ++i;
            while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i])))
                ++i;
            if (i >= text.size() || (text[i] != '"' && text[i] != '\''))
                return fail("unquoted attribute " + name + " in <" + e.name + ">", here);
            const char quote = text[i++];
            const std::size_t end = text.find(quote, i);
            if (end == std::string::npos)
                return fail("unterminated attribute " + name + " in <" + e.name + ">", here);
            e.attributes[name] = decode(text.substr(i, end - i));
            i = end + 1;
        }
        elements.push_back(std::move(e));
        at = i;
    }
    return elements;
}

} // namespace hm::agent::xml
