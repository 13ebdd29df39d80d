#pragma once
// Reading input files as text: bytes to UTF-8 (Latin-1 files are converted), lines without
// CR/LF, and number parsing that reports the line.

#include <string>
#include <string_view>
#include <vector>

namespace arbormesh::skeleton::detail {

/// Reads the whole file. Valid UTF-8 is kept; anything else is taken as Latin-1 and converted.
/// A NUL byte makes it binary: InputError. @throws InputError when it cannot be opened.
std::string read_text_file(const std::string& path);

/// Splits on LF, dropping a trailing CR on each line. Line i of the result is line i+1 of the file.
std::vector<std::string_view> split_lines(std::string_view text);

/// Splits on one separator character, keeping empty fields.
std::vector<std::string_view> split(std::string_view s, char sep);
/// Splits on runs of spaces/tabs, dropping empty fields.
std::vector<std::string_view> split_ws(std::string_view s);
/// Splits on any of the characters in `seps`, treating runs as one (e.g. ", \t").
std::vector<std::string_view> split_any(std::string_view s, std::string_view seps);
/// The same into `out` (cleared first), for loops over many lines.
void split_any(std::string_view s, std::string_view seps, std::vector<std::string_view>& out);

std::string_view trim(std::string_view s);
bool iequals(std::string_view a, std::string_view b);
std::string to_lower(std::string_view s);

/// Parses a whole field (after trimming) as a finite or non-finite double; false on trailing
/// garbage or an empty field. Accepts `2.2903e+00`, `-5.4124e-005`, `nan`, `inf`.
bool parse_double(std::string_view s, double& out);
/// Parses a whole field as a 64-bit integer.
bool parse_int(std::string_view s, long long& out);

/// Parses an integer that some writers print as a double ("3.0"): any integral value up to 2^53.
bool parse_integral(std::string_view s, long long& out);

/// Recognises arbormesh's unit comment: the text after `#` is `unit: <name>` or `units: <name>`
/// (also with `=`), case-insensitive. False for any other comment, so free-form comments that
/// merely mention a unit are left alone.
bool unit_from_comment(std::string_view comment, std::string& unit);

/// Parses a number or throws InputError(path, line, "<what>: expected a number, found '<s>'").
double require_double(std::string_view s, const std::string& path, long line, const std::string& what);
long long require_int(std::string_view s, const std::string& path, long line, const std::string& what);

}  // namespace arbormesh::skeleton::detail
