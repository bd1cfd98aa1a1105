// The report Document and its HTML writer (self-contained: inline CSS, images copied beside the page, no script,
// no network reference).
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "radiomap/check/output_dir.hpp"
#include "radiomap/error.hpp"
#include "radiomap/report/document.hpp"

#include "radiomap/io/text.hpp"

namespace fs = std::filesystem;

namespace radiomap::report {

Block Block::paragraph(std::string text) {
  Block b;
  b.kind = Kind::kParagraph;
  b.text = std::move(text);
  return b;
}
Block Block::key_values(std::vector<std::pair<std::string, std::string>> items) {
  Block b;
  b.kind = Kind::kKeyValues;
  b.items = std::move(items);
  return b;
}
Block Block::table_of(Table t) {
  Block b;
  b.kind = Kind::kTable;
  b.table = std::move(t);
  return b;
}
Block Block::figure_of(std::string image_path, std::string caption, int text_cap_px) {
  Block b;
  b.kind = Kind::kFigure;
  b.figure = {std::move(image_path), std::move(caption), text_cap_px};
  return b;
}

namespace {

constexpr const char* kCss = R"(body{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif;font-size:14px;color:#1d1d1f;
max-width:1100px;margin:2em auto;padding:0 1.5em;line-height:1.45}
h1{font-size:1.9em;margin-bottom:.1em}h2{border-bottom:2px solid #2b6cb0;padding-bottom:.2em;margin-top:2em}
p.sub{color:#555;margin-top:0}nav{background:#f3f6fa;padding:.6em 1em;border-radius:6px}
nav a{margin-right:1.2em;color:#2b6cb0;text-decoration:none}
table{border-collapse:collapse;margin:1em 0;font-size:.9em}th,td{border:1px solid #c9d2dc;padding:.25em .6em}
th{background:#e8eef5;text-align:left}td.num{text-align:right;font-variant-numeric:tabular-nums}
caption{caption-side:top;text-align:left;font-weight:bold;padding:.3em 0}
dl.kv{display:grid;grid-template-columns:max-content auto;gap:.2em 1.5em}dl.kv dt{font-weight:bold}dl.kv dd{margin:0}
figure{margin:1.2em 0}figure img{max-width:100%;border:1px solid #c9d2dc}figcaption{color:#444;font-size:.9em}
footer{margin-top:3em;color:#777;font-size:.85em})";

}  // namespace

HtmlResult write_html(const Document& doc, const std::string& dir, const std::string& html_name,
                      const std::string& pdf_name) {
  HtmlResult res;
  const fs::path root(dir);
  std::error_code ec;
  fs::create_directories(root / "images", ec);
  if (ec) throw IoError((root / "images").string() + ": cannot create folder: " + ec.message());

  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
                  io::escape_markup(doc.title) + "</title>\n<style>\n" + kCss + "\n</style>\n</head>\n<body>\n";
  h += "<h1>" + io::escape_markup(doc.title) + "</h1>\n";
  if (!doc.subtitle.empty()) h += "<p class=\"sub\">" + io::escape_markup(doc.subtitle) + "</p>\n";
  h += "<nav>";
  for (const auto& s : doc.sections) h += "<a href=\"#" + s.id + "\">" + io::escape_markup(s.title) + "</a>";
  if (!pdf_name.empty()) h += "<a href=\"" + io::escape_markup(pdf_name) + "\">PDF version</a>";
  h += "</nav>\n";

  int fig_no = 0;
  for (const auto& s : doc.sections) {
    h += "<section id=\"" + s.id + "\">\n<h2>" + io::escape_markup(s.title) + "</h2>\n";
    for (const auto& b : s.blocks) {
      switch (b.kind) {
        case Block::Kind::kParagraph:
          h += "<p>" + io::escape_markup(b.text) + "</p>\n";
          break;
        case Block::Kind::kKeyValues:
          h += "<dl class=\"kv\">\n";
          for (const auto& [k, v] : b.items)
            h += "<dt>" + io::escape_markup(k) + "</dt><dd>" + io::escape_markup(v) + "</dd>\n";
          h += "</dl>\n";
          break;
        case Block::Kind::kTable: {
          const Table& t = b.table;
          h += "<table>\n";
          if (!t.caption.empty()) h += "<caption>" + io::escape_markup(t.caption) + "</caption>\n";
          h += "<thead><tr>";
          for (const auto& c : t.header) h += "<th>" + io::escape_markup(c) + "</th>";
          h += "</tr></thead>\n<tbody>\n";
          for (const auto& row : t.rows) {
            h += "<tr>";
            for (std::size_t i = 0; i < row.size(); ++i) {
              const bool num = i < t.numeric.size() && t.numeric[i];
              h += std::string(num ? "<td class=\"num\">" : "<td>") + io::escape_markup(row[i]) + "</td>";
            }
            h += "</tr>\n";
          }
          h += "</tbody>\n</table>\n";
          break;
        }
        case Block::Kind::kFigure: {
          if (!fs::is_regular_file(b.figure.image_path))
            throw InputError(b.figure.image_path, "figure image missing (section '" + s.title + "')");
          char name[32];
          std::snprintf(name, sizeof name, "fig%02d.png", ++fig_no);
          const std::string rel = std::string("images/") + name;
          fs::copy_file(b.figure.image_path, root / rel, fs::copy_options::overwrite_existing, ec);
          if (ec) throw IoError((root / rel).string() + ": cannot copy figure: " + ec.message());
          res.images.push_back(rel);
          h += "<figure><img src=\"" + rel + "\" alt=\"" + io::escape_markup(b.figure.caption) +
               "\"><figcaption>Figure " + std::to_string(fig_no) + ". " + io::escape_markup(b.figure.caption) +
               "</figcaption></figure>\n";
          break;
        }
      }
    }
    h += "</section>\n";
  }
  h += "<footer>Written by radiomap. This page is self-contained: it opens offline.</footer>\n</body>\n</html>\n";
  res.html_path = (root / html_name).string();
  check::write_file_atomic(res.html_path, h);
  return res;
}

}  // namespace radiomap::report
