#pragma once
/// @file text.hpp
/// Small helpers for the line-oriented readers: strict number parsing with errors that name file, line, field.
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace radiomap::io {

/// Splits on any run of spaces/tabs (skip_empty) or on every `sep` (CSV-style, keeps empty fields).
std::vector<std::string> split_ws(std::string_view line);
std::vector<std::string> split_char(std::string_view line, char sep);

/// Parses the whole of `text` as a finite double; throws InputError(file, line, field, ...) otherwise.
double parse_double(const std::string& text, const std::string& file, std::size_t line, const std::string& field);
/// Parses the whole of `text` as an integer; throws InputError otherwise.
long long parse_int(const std::string& text, const std::string& file, std::size_t line, const std::string& field);

/// The record loop of the line-oriented numeric formats (TUM, KITTI poses, times files): every line of `path` that
/// is not blank and does not start with '#' must hold exactly fields.size() whitespace-separated finite numbers;
/// calls on_record(line number (1-based), the values, the fields as written) for each, in order. Throws
/// InputError naming file and line on a wrong count ("expected <layout>, found N fields") and file, line and
/// field (fields[i]) on a field that is not a finite number; InputError when the file cannot be opened.
void for_each_numeric_record(const std::string& path, const std::vector<const char*>& fields, const std::string& layout,
                             const std::function<void(std::size_t line, const std::vector<double>& values,
                                                      const std::vector<std::string>& tokens)>& on_record);

/// Escapes text for HTML and XML alike (the report's HTML, JUnit XML), as element content or as an attribute value
/// in double quotes (the only quotes radiomap writes): & < > " become entities, newline and tab numeric
/// references (so attribute values keep them), other control characters a space (not allowed in XML 1.0).
/// ' is kept as is: it needs no escape inside double quotes.
std::string escape_markup(const std::string& text);

/// Reads a whole file into a string; throws InputError when it cannot be opened.
std::string read_file(const std::string& path);
/// Reads a file's lines (without '\n' / '\r'); throws InputError when it cannot be opened.
std::vector<std::string> read_lines(const std::string& path);

}  // namespace radiomap::io
