// Small text helpers shared by the readers of text headers (MetaImage, NRRD, CSV).
#pragma once

#include <string>
#include <string_view>

namespace vista {

// `s` without leading and trailing spaces, tabs and carriage returns.
std::string trim(std::string_view s);

// The whole of `token` as a number, or InputError naming `where`. With `finite` (the usual
// case) NaN and infinity are refused too; NRRD lets some fields say "nan".
double parse_number(std::string_view token, const std::string& where, bool finite = true);

}  // namespace vista
