// Small text helpers shared by the readers of text headers (MetaImage, NRRD, CSV).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace vista {

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(std::string_view s);

// The whole of `token` as a number, or InputError naming `where`. With `finite` (the usual
// case) NaN and infinity are refused too; NRRD lets some fields say "nan".
double parse_number(std::string_view token, const std::string& where, bool finite = true);

// Whitespace-separated finite numbers ("1 0 0 0 ..."), each checked as parse_number does.
std::vector<double> parse_numbers(std::string_view text, const std::string& where);

}  // namespace vista
