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
  /// [px] cap height of the smallest text inside the image (render::ViewResult::min_text_cap_px); 0 = no text
  /// or unknown. The PDF writer scales the figure so that this text is at least PdfConfig::min_figure_text_pt.
  int text_cap_px = 0;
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
  static Block figure_of(std::string image_path, std::string caption, int text_cap_px = 0);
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
  /// [pt] the text inside figures (Figure::text_cap_px) is set at least this large: its capitals at least as
  /// tall as those of this size of the PDF's font (DejaVu Sans: 0.729 em). A figure that would be smaller on a
  /// portrait page goes on a landscape page (the same size turned); one too big even there is placed as large as
  /// that page allows and counted in PdfResult::figures_below_min_text (the report tiles long maps beforehand).
  double min_figure_text_pt = 7.0;
  std::string font = "DejaVu Sans";
};

/// The capitals of DejaVu Sans, the PDF's font, are 0.729 em tall (1493 of 2048 units).
constexpr double kDejaVuCapPerEm = 0.729;

/// [pt/px] the scale at which text with `text_cap_px` capitals is PdfConfig::min_figure_text_pt (0: no text).
inline double min_figure_scale(const PdfConfig& cfg, int text_cap_px) {
  return text_cap_px > 0 ? cfg.min_figure_text_pt * kDejaVuCapPerEm / text_cap_px : 0.0;
}

/// Where a figure went in the PDF.
struct PdfFigure {
  std::string image_path;
  int page = 0;                ///< 1-based
  bool landscape = false;      ///< on a landscape page
  double scale_pt_per_px = 0;  ///< [pt/px] the image's scale on the page (72 / its ppi)
  double text_pt = 0;          ///< [pt] the smallest text inside it, as a font size (0: Figure::text_cap_px = 0)
};

struct PdfResult {
  std::string pdf_path;
  int pages = 0;
  std::vector<PdfFigure> figures;          ///< in document order
  std::size_t figures_below_min_text = 0;  ///< figures whose text_pt < PdfConfig::min_figure_text_pt
};

/// Writes the PDF through a temporary name and an atomic rename. Throws InputError when a figure is missing or
/// not a readable PNG, IoError when cairo fails to write.
PdfResult write_pdf(const Document& doc, const std::string& pdf_path, const PdfConfig& cfg = {});

}  // namespace radiomap::report
