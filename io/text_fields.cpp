// Trimming and strict number parsing (std::from_chars: no locale, the whole token or nothing).
#include "io/text_fields.h"

#include <cctype>
#include <charconv>
#include <cmath>

#include "core/error.h"

namespace vista {

std::string trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

double parse_number(std::string_view token, const std::string& where, bool finite) {
  double x = 0.0;
  const auto r = std::from_chars(token.data(), token.data() + token.size(), x);
  if (r.ec != std::errc() || r.ptr != token.data() + token.size() || (finite && !std::isfinite(x)))
    throw InputError(
        where, "'" + std::string(token) + "' is not a " + (finite ? "finite number" : "number"));
  return x;
}

std::vector<double> parse_numbers(std::string_view text, const std::string& where) {
  std::vector<double> out;
  size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    if (j > i) out.push_back(parse_number(text.substr(i, j - i), where));
    i = j;
  }
  return out;
}

}  // namespace vista
