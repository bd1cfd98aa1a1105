#pragma once
/// @file text.hpp
/// Small helpers for the line-oriented readers: strict number parsing with errors that name file, line, field.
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

/// Reads a whole file into a string; throws InputError when it cannot be opened.
std::string read_file(const std::string& path);
/// Reads a file's lines (without '\n' / '\r'); throws InputError when it cannot be opened.
std::vector<std::string> read_lines(const std::string& path);

}  // namespace radiomap::io
