#pragma once
/// @file document.hpp
/// A report as plain data (title, sections of paragraphs, key-value lists, tables and figures) and its two
/// writers: self-contained HTML (images copied beside it, no script, no network reference) and PDF (cairo).
/// Both writers render the same Document, so the HTML and the PDF carry the same content.
///
/// Thread safety: the writers share no state; one call per output file.
#include <string>
#include <utility>
#include <vector>

namespace radiomap::report {

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< each row has header.size() cells
  std::vector<bool> numeric;                   ///< per column: right-aligned (empty = all left)
  std::string caption;
};

struct Figure {
  std::string image_path;  ///< a PNG on disk (absolute, or relative to the working directory)
  std::string caption;
};

struct Block {
  enum class Kind { kParagraph, kKeyValues, kTable, kFigure };
  Kind kind = Kind::kParagraph;
  std::string text;                                        ///< kParagraph
  std::vector<std::pair<std::string, std::string>> items;  ///< kKeyValues
  Table table;                                             ///< kTable
  Figure figure;                                           ///< kFigure

  static Block paragraph(std::string text);
  static Block key_values(std::vector<std::pair<std::string, std::string>> items);
  static Block table_of(Table t);
  static Block figure_of(std::string image_path, std::string caption);
};

struct Section {
  std::string id;  ///< HTML anchor ([a-z0-9-]); unique in the document
  std::string title;
  std::vector<Block> blocks;
};

struct Document {
  std::string title;
  std::string subtitle;
  std::vector<Section> sections;
};

struct HtmlResult {
  std::string html_path;
  std::vector<std::string> images;  ///< paths (relative to the HTML folder) of the copied images, in order
};

/// Writes `dir`/`html_name` and copies every figure into `dir`/images/ as figNN.png (NN = order in the document).
/// `pdf_name`, when not empty, is linked from the page (it must be written beside it by the caller).
/// Throws InputError when a figure's image is missing, IoError when writing fails. The folder must exist.
HtmlResult write_html(const Document& doc, const std::string& dir, const std::string& html_name,
                      const std::string& pdf_name = "");

struct PdfConfig {
  double page_width_pt = 595.28;   ///< [pt] A4 portrait
  double page_height_pt = 841.89;  ///< [pt]
  double margin_pt = 48.0;         ///< [pt]
  double body_font_pt = 9.5;       ///< [pt]
  double table_font_pt = 7.5;      ///< [pt] tables shrink to no less than table_min_font_pt to fit the width
  double table_min_font_pt = 7.0;  ///< [pt] (text stays >= 7 pt: wide tables wrap their cells instead)
  std::string font = "DejaVu Sans";
};

struct PdfResult {
  std::string pdf_path;
  int pages = 0;
};

/// Writes the PDF through a temporary name and an atomic rename. Throws InputError when a figure is missing or
/// not a readable PNG, IoError when cairo fails to write.
PdfResult write_pdf(const Document& doc, const std::string& pdf_path, const PdfConfig& cfg = {});

}  // namespace radiomap::report
