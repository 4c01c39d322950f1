// Test helper: a strict check that text is well-formed XML as the study's
// SVG writer produces it (elements, quoted attributes, the five predefined
// entities, one root), and counting of elements by class.
#ifndef SIMCOV_CLI_STUDY_TESTING_XML_CHECK_H_
#define SIMCOV_CLI_STUDY_TESTING_XML_CHECK_H_

#include <cctype>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace simcov::study::testing {

// Empty when well-formed; else what is wrong and where.
inline std::string XmlProblem(const std::string& text) {
  size_t i = 0;
  if (absl::StartsWith(text, "<?xml")) {
    i = text.find("?>");
    if (i == std::string::npos) return "unterminated XML declaration";
    i += 2;
  }
  std::vector<std::string> open;
  int roots = 0;
  auto entity_ok = [&](size_t at) {
    for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"}) {
      if (text.compare(at, std::string(e).size(), e) == 0) return true;
    }
    return false;
  };
  auto name_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' ||
           c == '_' || c == ':' || c == '.';
  };
  while (i < text.size()) {
    const char c = text[i];
    if (c == '&') {
      if (!entity_ok(i)) return absl::StrCat("bad entity at ", i);
      ++i;
      continue;
    }
    if (c == '>') return absl::StrCat("stray '>' at ", i);
    if (c != '<') {
      if (open.empty() && !std::isspace(static_cast<unsigned char>(c))) {
        return absl::StrCat("text outside the root at ", i);
      }
      ++i;
      continue;
    }
    const bool closing = i + 1 < text.size() && text[i + 1] == '/';
    size_t j = i + (closing ? 2 : 1);
    const size_t name_start = j;
    while (j < text.size() && name_char(text[j])) ++j;
    const std::string name = text.substr(name_start, j - name_start);
    if (name.empty()) return absl::StrCat("tag without a name at ", i);
    if (closing) {
      if (j >= text.size() || text[j] != '>') {
        return absl::StrCat("bad closing tag at ", i);
      }
      if (open.empty() || open.back() != name) {
        return absl::StrCat("</", name, "> does not close <",
                            open.empty() ? "" : open.back(), ">");
      }
      open.pop_back();
      i = j + 1;
      continue;
    }
    // Attributes: name="value" separated by whitespace.
    while (true) {
      while (j < text.size() &&
             std::isspace(static_cast<unsigned char>(text[j]))) {
        ++j;
      }
      if (j >= text.size()) return "unterminated tag";
      if (text[j] == '>' || text.compare(j, 2, "/>") == 0) break;
      const size_t an = j;
      while (j < text.size() && name_char(text[j])) ++j;
      if (j == an || j + 1 >= text.size() || text[j] != '=' ||
          text[j + 1] != '"') {
        return absl::StrCat("bad attribute in <", name, "> at ", an);
      }
      j += 2;
      while (j < text.size() && text[j] != '"') {
        if (text[j] == '<') return absl::StrCat("'<' in an attribute at ", j);
        if (text[j] == '&' && !entity_ok(j)) {
          return absl::StrCat("bad entity in an attribute at ", j);
        }
        ++j;
      }
      if (j >= text.size()) return "unterminated attribute";
      ++j;
    }
    if (open.empty()) ++roots;
    if (text[j] == '/') {
      i = j + 2;
    } else {
      open.push_back(name);
      i = j + 1;
    }
  }
  if (!open.empty()) return absl::StrCat("<", open.back(), "> never closed");
  if (roots != 1) return absl::StrCat(roots, " root elements");
  return "";
}

// Number of occurrences of `needle` (e.g. R"(class="bar")").
inline int CountOf(const std::string& text, const std::string& needle) {
  int n = 0;
  for (size_t at = text.find(needle); at != std::string::npos;
       at = text.find(needle, at + needle.size())) {
    ++n;
  }
  return n;
}

}  // namespace simcov::study::testing

#endif  // SIMCOV_CLI_STUDY_TESTING_XML_CHECK_H_
