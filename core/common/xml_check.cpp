#include "core/common/xml_check.h"

#include <algorithm>
#include <vector>

#include "core/common/error.h"

namespace geomatch {

void CheckXmlWellFormed(const std::string& text, const std::filesystem::path& path) {
  auto fail = [&](size_t at, const std::string& what) {
    const long line = 1 + std::count(text.begin(), text.begin() + std::min(at, text.size()), '\n');
    ThrowFileError(path, "malformed XML at line " + std::to_string(line) + ": " + what);
  };
  // Skips from `from` past `terminator`, or fails naming `what` as unterminated.
  auto skip_past = [&](size_t from, const std::string& terminator, const std::string& what) {
    const size_t end = text.find(terminator, from);
    if (end == std::string::npos) fail(from, "unterminated " + what);
    return end + terminator.size();
  };
  std::vector<std::pair<std::string, size_t>> open;
  bool root_closed = false;
  size_t i = 0;
  while (i < text.size()) {
    if (text[i] != '<') {
      if (open.empty() && !std::isspace(static_cast<unsigned char>(text[i]))) {
        fail(i, root_closed ? "text after the root element" : "text before the root element");
      }
      ++i;
      continue;
    }
    if (text.compare(i, 4, "<!--") == 0) {
      i = skip_past(i + 4, "-->", "comment");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      i = skip_past(i + 9, "]]>", "CDATA section");
    } else if (text.compare(i, 2, "<?") == 0) {
      i = skip_past(i + 2, "?>", "processing instruction");
    } else if (text.compare(i, 2, "<!") == 0) {
      i = skip_past(i + 2, ">", "declaration");
    } else {
      // A tag: find its end outside quoted attribute values.
      size_t j = i + 1;
      char quote = 0;
      while (j < text.size() && (quote || text[j] != '>')) {
        if (quote && text[j] == quote) {
          quote = 0;
        } else if (!quote && (text[j] == '"' || text[j] == '\'')) {
          quote = text[j];
        } else if (!quote && text[j] == '<') {
          fail(j, "'<' inside a tag");
        }
        ++j;
      }
      if (j >= text.size()) fail(i, "unterminated tag");
      const bool closing = text[i + 1] == '/';
      const bool self_closing = text[j - 1] == '/';
      const size_t name_start = i + (closing ? 2 : 1);
      size_t name_end = name_start;
      while (name_end < j && !std::isspace(static_cast<unsigned char>(text[name_end])) &&
             text[name_end] != '/' && text[name_end] != '>') {
        ++name_end;
      }
      const std::string name = text.substr(name_start, name_end - name_start);
      if (name.empty()) fail(i, "tag without a name");
      if (closing) {
        if (open.empty()) fail(i, "closing tag </" + name + "> without an open element");
        if (open.back().first != name) {
          fail(i, "closing tag </" + name + "> does not match <" + open.back().first + ">");
        }
        open.pop_back();
        if (open.empty()) root_closed = true;
      } else {
        if (open.empty() && root_closed) fail(i, "second root element <" + name + ">");
        if (!self_closing) {
          open.emplace_back(name, i);
        } else if (open.empty()) {
          root_closed = true;
        }
      }
      i = j + 1;
    }
  }
  if (!open.empty()) fail(open.back().second, "element <" + open.back().first + "> is never closed");
  if (!root_closed) fail(text.size(), "no root element");
}

}  // namespace geomatch
