// The PDF writer: lays a report Document out on A4 pages with cairo (text stays text, so pdftotext reads it).
#include <cairo-pdf.h>
#include <cairo.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "radiomap/error.hpp"
#include "radiomap/io/atomic_file.hpp"
#include "radiomap/report/document.hpp"

namespace fs = std::filesystem;

namespace radiomap::report {
namespace {

/// Byte length of the UTF-8 sequence starting with `c` (1 for a stray continuation byte).
std::size_t utf8_len(unsigned char c) {
  if (c >= 0xF0) return 4;
  if (c >= 0xE0) return 3;
  if (c >= 0xC0) return 2;
  return 1;
}

class PdfWriter {
 public:
  PdfWriter(const std::string& path, const PdfConfig& cfg, const std::string& title) : cfg_(cfg) {
    surface_ = cairo_pdf_surface_create(path.c_str(), cfg.page_width_pt, cfg.page_height_pt);
    if (cairo_surface_status(surface_) != CAIRO_STATUS_SUCCESS) {
      cairo_surface_destroy(surface_);
      throw IoError(path + ": cannot create PDF: " + cairo_status_to_string(cairo_surface_status(surface_)));
    }
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_TITLE, title.c_str());
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_CREATOR, "radiomap");
    // No creation date: same inputs give byte-identical PDFs (cairo writes none for an empty date).
    cairo_pdf_surface_set_metadata(surface_, CAIRO_PDF_METADATA_CREATE_DATE, "");
    cr_ = cairo_create(surface_);
    y_ = cfg_.margin_pt;
  }
  ~PdfWriter() {
    if (cr_) cairo_destroy(cr_);
    if (surface_) cairo_surface_destroy(surface_);
  }
  PdfWriter(const PdfWriter&) = delete;
  PdfWriter& operator=(const PdfWriter&) = delete;

  double left() const { return cfg_.margin_pt; }
  /// The current page's size (a landscape page is the portrait one turned).
  double page_w() const { return landscape_ ? cfg_.page_height_pt : cfg_.page_width_pt; }
  double page_h() const { return landscape_ ? cfg_.page_width_pt : cfg_.page_height_pt; }
  double width() const { return page_w() - 2 * cfg_.margin_pt; }
  double bottom() const { return page_h() - cfg_.margin_pt - 12.0; }

  void font(double size, bool bold = false, bool italic = false) {
    cairo_select_font_face(cr_, cfg_.font.c_str(), italic ? CAIRO_FONT_SLANT_ITALIC : CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    size_ = size;
  }
  double advance(const std::string& s) {
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    return e.x_advance;
  }
  double line_height() const { return size_ * 1.35; }

  void new_page() { new_page(landscape_); }
  void new_page(bool landscape) {
    footer();
    cairo_show_page(cr_);
    ++page_;
    y_ = cfg_.margin_pt;
    set_orientation(landscape);
  }
  /// Continues on a page of this orientation: the current one when it is, or when nothing is on it yet (it is
  /// turned), else a new page.
  void orient(bool landscape) {
    if (landscape == landscape_) return;
    if (y_ > cfg_.margin_pt + 1e-6)
      new_page(landscape);
    else
      set_orientation(landscape);
  }
  void set_orientation(bool landscape) {
    if (landscape == landscape_) return;
    landscape_ = landscape;
    cairo_pdf_surface_set_size(surface_, page_w(), page_h());  // before anything is drawn on the page
  }
  void ensure(double h) {
    if (y_ + h > bottom() && y_ > cfg_.margin_pt + 1e-6) new_page();
  }

  /// Greedy word wrap to `w` points; words longer than a line are broken between UTF-8 characters.
  std::vector<std::string> wrap(const std::string& text, double w) {
    std::vector<std::string> lines;
    std::string cur;
    std::size_t i = 0;
    auto flush = [&] {
      lines.push_back(cur);
      cur.clear();
    };
    while (i <= text.size()) {
      std::size_t j = text.find_first_of(" \n", i);
      if (j == std::string::npos) j = text.size();
      std::string word = text.substr(i, j - i);
      const std::string candidate = cur.empty() ? word : cur + " " + word;
      if (advance(candidate) <= w) {
        cur = candidate;
      } else {
        if (!cur.empty()) flush();
        while (advance(word) > w && word.size() > 1) {  // break an over-long word
          std::size_t k = 0, fit = 0;
          while (k < word.size()) {
            const std::size_t n = utf8_len(static_cast<unsigned char>(word[k]));
            if (advance(word.substr(0, k + n)) > w) break;
            k += n;
            fit = k;
          }
          if (fit == 0) fit = utf8_len(static_cast<unsigned char>(word[0]));
          lines.push_back(word.substr(0, fit));
          word = word.substr(fit);
        }
        cur = word;
      }
      if (j < text.size() && text[j] == '\n') flush();
      i = j + 1;
    }
    if (!cur.empty() || lines.empty()) flush();
    return lines;
  }

  void show(double x, double baseline, const std::string& s) {
    cairo_move_to(cr_, x, baseline);
    cairo_show_text(cr_, s.c_str());
  }

  void paragraph(const std::string& text, double size, bool bold = false, bool italic = false, double after = 5.0) {
    font(size, bold, italic);
    cairo_set_source_rgb(cr_, 0.1, 0.1, 0.12);
    for (const auto& l : wrap(text, width())) {
      ensure(line_height());
      y_ += line_height();
      show(left(), y_ - 0.3 * size_, l);
    }
    y_ += after;
  }

  void title(const std::string& t, const std::string& sub) {
    paragraph(t, 20.0, true, false, 2.0);
    if (!sub.empty()) paragraph(sub, 10.0, false, false, 6.0);
    rule(0.17, 0.42, 0.69, 1.5);
    y_ += 8.0;
  }

  void rule(double r, double g, double b, double w) {
    cairo_set_source_rgb(cr_, r, g, b);
    cairo_set_line_width(cr_, w);
    cairo_move_to(cr_, left(), y_);
    cairo_line_to(cr_, left() + width(), y_);
    cairo_stroke(cr_);
  }

  void heading(const std::string& t) {
    ensure(14.0 * 1.35 + 80.0);  // no heading alone at the foot of a page
    y_ += 8.0;
    paragraph(t, 14.0, true, false, 2.0);
    rule(0.17, 0.42, 0.69, 1.0);
    y_ += 6.0;
  }

  void key_values(const std::vector<std::pair<std::string, std::string>>& items) {
    font(cfg_.body_font_pt, true);
    double kw = 0;
    for (const auto& kv : items) kw = std::max(kw, advance(kv.first));
    kw = std::min(kw + 12.0, width() * 0.45);
    for (const auto& [k, v] : items) {
      font(cfg_.body_font_pt, true);
      const auto kl = wrap(k, kw - 8.0);
      font(cfg_.body_font_pt);
      const auto vl = wrap(v, width() - kw);
      const std::size_t n = std::max(kl.size(), vl.size());
      ensure(n * line_height());
      const double top = y_;
      cairo_set_source_rgb(cr_, 0.1, 0.1, 0.12);
      font(cfg_.body_font_pt, true);
      for (std::size_t i = 0; i < kl.size(); ++i) show(left(), top + (i + 1) * line_height() - 0.3 * size_, kl[i]);
      font(cfg_.body_font_pt);
      for (std::size_t i = 0; i < vl.size(); ++i) show(left() + kw, top + (i + 1) * line_height() - 0.3 * size_, vl[i]);
      y_ = top + n * line_height();
    }
    y_ += 6.0;
  }

  void table(const Table& t) {
    const std::size_t nc = t.header.size();
    if (nc == 0) return;
    if (!t.caption.empty()) paragraph(t.caption, cfg_.body_font_pt, true, false, 2.0);
    const double pad = 3.0;
    // Column widths at the table font: `natural` = the widest cell (headers may wrap, so only their longest
    // word counts), `least` = the longest word (not broken if avoidable). Shrink the font first, then the
    // columns towards their least widths, to fit the page width.
    auto longest_word = [&](const std::string& text) {
      double m = 0.0;
      std::size_t i = 0;
      while (i <= text.size()) {
        std::size_t j = text.find(' ', i);
        if (j == std::string::npos) j = text.size();
        m = std::max(m, advance(text.substr(i, j - i)));
        i = j + 1;
      }
      return m;
    };
    std::vector<double> least(nc, 0.0);
    auto natural = [&](double fs_pt) {
      std::vector<double> w(nc, 0.0);
      std::fill(least.begin(), least.end(), 0.0);
      font(fs_pt, true);
      for (std::size_t c = 0; c < nc; ++c) w[c] = least[c] = longest_word(t.header[c]) + 2 * pad + 0.5;
      font(fs_pt);
      for (const auto& row : t.rows)
        for (std::size_t c = 0; c < nc && c < row.size(); ++c) {
          w[c] = std::max(w[c], advance(row[c]) + 2 * pad + 0.5);
          least[c] = std::max(least[c], longest_word(row[c]) + 2 * pad + 0.5);
        }
      return w;
    };
    double fs = cfg_.table_font_pt;
    std::vector<double> w = natural(fs);
    double total = std::accumulate(w.begin(), w.end(), 0.0);
    if (total > width()) {
      fs = std::max(cfg_.table_min_font_pt, fs * width() / total);
      w = natural(fs);
      total = std::accumulate(w.begin(), w.end(), 0.0);
    }
    if (total > width()) {
      const double sum_least = std::accumulate(least.begin(), least.end(), 0.0);
      if (sum_least <= width()) {
        const double spare = width() - sum_least, want = total - sum_least;
        for (std::size_t c = 0; c < nc; ++c) w[c] = least[c] + spare * (w[c] - least[c]) / want;
      } else {
        for (std::size_t c = 0; c < nc; ++c) w[c] = least[c] * width() / sum_least;
      }
    }
    const double lh = fs * 1.3;
    auto row_lines = [&](const std::vector<std::string>& row, bool bold) {
      font(fs, bold);
      std::vector<std::vector<std::string>> cells(nc);
      for (std::size_t c = 0; c < nc; ++c) cells[c] = wrap(c < row.size() ? row[c] : "", w[c] - 2 * pad);
      return cells;
    };
    auto draw_row = [&](const std::vector<std::vector<std::string>>& cells, bool header) {
      std::size_t n = 1;
      for (const auto& c : cells) n = std::max(n, c.size());
      const double h = n * lh + 2 * pad;
      double x = left();
      if (header) {
        cairo_set_source_rgb(cr_, 0.91, 0.93, 0.96);
        cairo_rectangle(cr_, x, y_, std::accumulate(w.begin(), w.end(), 0.0), h);
        cairo_fill(cr_);
      }
      font(fs, header);
      for (std::size_t c = 0; c < nc; ++c) {
        cairo_set_source_rgb(cr_, 0.79, 0.82, 0.86);
        cairo_set_line_width(cr_, 0.5);
        cairo_rectangle(cr_, x, y_, w[c], h);
        cairo_stroke(cr_);
        cairo_set_source_rgb(cr_, 0.1, 0.1, 0.12);
        const bool num = !header && c < t.numeric.size() && t.numeric[c];
        for (std::size_t i = 0; i < cells[c].size(); ++i) {
          const double tx = num ? x + w[c] - pad - advance(cells[c][i]) : x + pad;
          show(tx, y_ + pad + (i + 1) * lh - 0.3 * fs, cells[c][i]);
        }
        x += w[c];
      }
      y_ += h;
    };
    const auto head = row_lines(t.header, true);
    auto head_h = [&] {
      std::size_t n = 1;
      for (const auto& c : head) n = std::max(n, c.size());
      return n * lh + 2 * pad;
    }();
    ensure(head_h + lh + 2 * pad);
    draw_row(head, true);
    for (const auto& row : t.rows) {
      const auto cells = row_lines(row, false);
      std::size_t n = 1;
      for (const auto& c : cells) n = std::max(n, c.size());
      if (y_ + n * lh + 2 * pad > bottom()) {
        new_page();
        draw_row(head, true);  // repeat the header on the new page
      }
      draw_row(cells, false);
    }
    y_ += 8.0;
  }

  void figure(const Figure& f, int number) {
    if (!fs::is_regular_file(f.image_path)) throw InputError(f.image_path, "figure image missing");
    cairo_surface_t* img = cairo_image_surface_create_from_png(f.image_path.c_str());
    if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
      const std::string why = cairo_status_to_string(cairo_surface_status(img));
      cairo_surface_destroy(img);
      throw InputError(f.image_path, "not a readable PNG: " + why);
    }
    const double iw = cairo_image_surface_get_width(img), ih = cairo_image_surface_get_height(img);
    const double need = min_scale(f);
    font(cfg_.body_font_pt - 1.0, false, true);
    const std::string cap = "Figure " + std::to_string(number) + ". " + f.caption;
    double s = scale_on(landscape_, iw, ih, cap, need);
    if (s < need - 1e-9) {  // too small here: the other orientation when it does better
      const double other = scale_on(!landscape_, iw, ih, cap, need);
      if (other > s + 1e-9) {
        orient(!landscape_);
        s = other;
      }
    }
    font(cfg_.body_font_pt - 1.0, false, true);
    const auto cap_lines = wrap(cap, width());
    ensure(ih * s + 4.0 + cap_lines.size() * line_height());
    const double x = left() + (width() - iw * s) / 2.0;
    cairo_save(cr_);
    cairo_translate(cr_, x, y_);
    cairo_scale(cr_, s, s);
    cairo_set_source_surface(cr_, img, 0, 0);
    cairo_paint(cr_);
    cairo_restore(cr_);
    cairo_surface_destroy(img);
    cairo_set_source_rgb(cr_, 0.79, 0.82, 0.86);
    cairo_set_line_width(cr_, 0.5);
    cairo_rectangle(cr_, x, y_, iw * s, ih * s);
    cairo_stroke(cr_);
    PdfFigure placed;
    placed.image_path = f.image_path;
    placed.page = page_;
    placed.landscape = landscape_;
    placed.scale_pt_per_px = s;
    placed.text_pt = f.text_cap_px > 0 ? f.text_cap_px * s / kDejaVuCapPerEm : 0.0;
    placed_.push_back(placed);
    y_ += ih * s + 4.0;
    paragraph(cap, cfg_.body_font_pt - 1.0, false, true, 8.0);
  }

  /// [pt/px] the scale that keeps the figure's text at min_figure_text_pt or more (0: it states no text size).
  double min_scale(const Figure& f) const { return min_figure_scale(cfg_, f.text_cap_px); }

  /// The scale of an iw x ih px figure with this caption on a page of this orientation: the usual size (the page
  /// width, at most 62 % of a portrait page's height, never above 1 pt/px) or, when that leaves its text below
  /// min_figure_text_pt, as large as a whole page allows.
  double scale_on(bool landscape, double iw, double ih, const std::string& cap, double need) {
    const bool was = landscape_;
    landscape_ = landscape;  // page geometry only; nothing is drawn
    const double w = width(), content_h = bottom() - cfg_.margin_pt;
    font(cfg_.body_font_pt - 1.0, false, true);
    const double cap_h = wrap(cap, w).size() * line_height() + 12.0;
    landscape_ = was;
    const double whole = std::min({w / iw, (content_h - cap_h) / ih, 1.0});
    const double usual = std::min(whole, (landscape ? content_h - cap_h : 0.62 * content_h) / ih);
    return usual >= need - 1e-9 ? usual : whole;
  }
  const std::vector<PdfFigure>& placed() const { return placed_; }

  /// Whether `f` would go on a landscape page (its text too small on a portrait one): a section opening with such a
  /// figure starts its heading there, not alone at the foot of the portrait page before.
  bool wants_landscape(const Figure& f, int number) {
    if (f.text_cap_px <= 0) return false;
    cairo_surface_t* img = cairo_image_surface_create_from_png(f.image_path.c_str());
    const bool ok = cairo_surface_status(img) == CAIRO_STATUS_SUCCESS;
    const double iw = ok ? cairo_image_surface_get_width(img) : 0, ih = ok ? cairo_image_surface_get_height(img) : 0;
    cairo_surface_destroy(img);
    if (!ok) return false;  // figure() names the bad PNG
    const double need = min_scale(f);
    const std::string cap = "Figure " + std::to_string(number) + ". " + f.caption;
    const double portrait = scale_on(false, iw, ih, cap, need);
    return portrait < need - 1e-9 && scale_on(true, iw, ih, cap, need) > portrait + 1e-9;
  }

  int finish(const std::string& path) {
    footer();
    cairo_show_page(cr_);
    cairo_destroy(cr_);
    cr_ = nullptr;
    cairo_surface_finish(surface_);
    const cairo_status_t st = cairo_surface_status(surface_);
    cairo_surface_destroy(surface_);
    surface_ = nullptr;
    if (st != CAIRO_STATUS_SUCCESS) throw IoError(path + ": writing the PDF failed: " + cairo_status_to_string(st));
    return page_;
  }

  void footer() {
    font(7.5);
    cairo_set_source_rgb(cr_, 0.45, 0.45, 0.5);
    const std::string s = "radiomap report - page " + std::to_string(page_);
    show(left() + (width() - advance(s)) / 2.0, page_h() - cfg_.margin_pt * 0.6, s);
  }

 private:
  PdfConfig cfg_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
  double y_ = 0.0;
  double size_ = 10.0;
  int page_ = 1;
  bool landscape_ = false;
  std::vector<PdfFigure> placed_;
};

}  // namespace

PdfResult write_pdf(const Document& doc, const std::string& pdf_path, const PdfConfig& cfg) {
  // Check the figures before anything is written.
  for (const auto& s : doc.sections)
    for (const auto& b : s.blocks)
      if (b.kind == Block::Kind::kFigure && !fs::is_regular_file(b.figure.image_path))
        throw InputError(b.figure.image_path, "figure image missing (section '" + s.title + "')");
  PdfResult res;
  io::publish_file(pdf_path, [&](const std::string& tmp) {
    PdfWriter w(tmp, cfg, doc.title);
    w.title(doc.title, doc.subtitle);
    int fig = 0;
    for (const auto& s : doc.sections) {
      // Text goes on portrait pages; a figure picks its page's orientation (PdfConfig::min_figure_text_pt).
      const bool opens_with_figure = !s.blocks.empty() && s.blocks.front().kind == Block::Kind::kFigure;
      w.orient(opens_with_figure && w.wants_landscape(s.blocks.front().figure, fig + 1));
      w.heading(s.title);
      for (const auto& b : s.blocks) {
        if (b.kind != Block::Kind::kFigure) w.orient(false);
        switch (b.kind) {
          case Block::Kind::kParagraph:
            w.paragraph(b.text, cfg.body_font_pt);
            break;
          case Block::Kind::kKeyValues:
            w.key_values(b.items);
            break;
          case Block::Kind::kTable:
            w.table(b.table);
            break;
          case Block::Kind::kFigure:
            w.figure(b.figure, ++fig);
            break;
        }
      }
    }
    res.figures = w.placed();
    res.pages = w.finish(tmp);
  });
  res.pdf_path = pdf_path;
  for (const auto& f : res.figures)
    if (f.text_pt > 0 && f.text_pt < cfg.min_figure_text_pt - 1e-6) ++res.figures_below_min_text;
  return res;
}

}  // namespace radiomap::report
