#include "ballast/shape/report/html.h"

#include <cmath>
#include <cstdio>

namespace ballast::report {

std::string number_cell(double v, int significant) {
  if (!std::isfinite(v)) return "-";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", significant, v);
  return b;
}

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

constexpr const char* kStyle = R"(
:root { --a: #1f77b4; --b: #d95f02; --ink: #1b1b1b; --rule: #c8c8c8; }
* { box-sizing: border-box; }
body { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: var(--ink); margin: 0 auto;
       max-width: 1180px; padding: 16px 24px 48px; line-height: 1.4; font-size: 14px; }
h1 { font-size: 22px; margin: 8px 0 4px; } h2 { font-size: 18px; margin: 28px 0 8px; border-bottom: 1px solid var(--rule); }
h3 { font-size: 15px; margin: 18px 0 4px; }
p.meta { color: #555; margin: 2px 0; }
table { border-collapse: collapse; margin: 8px 0 12px; font-size: 13px; }
th, td { border-bottom: 1px solid var(--rule); padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.differs td { background: #fff1e6; }
.tag-a { color: var(--a); font-weight: bold; } .tag-b { color: var(--b); font-weight: bold; }
.plots { display: grid; grid-template-columns: repeat(2, minmax(0, 1fr)); gap: 8px; break-inside: avoid; }
.plots svg, .gallery svg { max-width: 100%; height: auto; display: block; }
.stat { break-inside: avoid; page-break-inside: avoid; }
.gallery { display: grid; grid-template-columns: repeat(6, minmax(0, 1fr)); gap: 6px; }
.gallery figure { margin: 0; border: 1px solid var(--rule); padding: 4px; break-inside: avoid; }
.gallery figcaption { font-size: 11px; color: #444; overflow-wrap: anywhere; }
pre { background: #f7f7f7; border: 1px solid var(--rule); padding: 8px; font-size: 11px; white-space: pre-wrap;
      overflow-wrap: anywhere; max-height: 420px; overflow: auto; }
.note { background: #f4f8fb; border-left: 3px solid var(--a); padding: 6px 10px; margin: 8px 0; }
.warn { background: #fff4e0; border-left: 3px solid var(--b); padding: 6px 10px; margin: 8px 0; }
@media print {
  body { max-width: none; padding: 0; font-size: 11px; }
  pre { max-height: none; overflow: visible; }
  h2 { break-after: avoid; }
  .gallery { grid-template-columns: repeat(4, minmax(0, 1fr)); }
}
)";

constexpr const char* kScript = R"(<script>
(function () {
  var errors = 0;
  window.addEventListener('error', function () {
    errors += 1;
    document.documentElement.setAttribute('data-js-errors', String(errors));
  });
  window.addEventListener('load', function () {
    document.documentElement.setAttribute('data-js-errors', String(errors));
    document.documentElement.setAttribute('data-loaded', 'yes');
  });
})();
</script>)";

}  // namespace

std::string html_page(const std::string& title, const std::string& body) {
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\" data-js-errors=\"0\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" + html_escape(title) +
         "</title>\n<style>" + kStyle + "</style>\n" + kScript + "\n</head>\n<body>\n";
  out += body;
  out += "\n</body>\n</html>\n";
  return out;
}

std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       size_t numeric_from, size_t numeric_to) {
  auto numeric = [&](size_t i) { return i >= numeric_from && i < numeric_to; };
  std::string out = "<table>\n<thead><tr>";
  for (size_t i = 0; i < header.size(); ++i) out += (numeric(i) ? "<th class=\"num\">" : "<th>") + header[i] + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    size_t first = 0;
    std::string tr = "<tr>";
    if (!row.empty() && row[0].rfind("!differs!", 0) == 0) tr = "<tr class=\"differs\">";
    out += tr;
    for (size_t i = first; i < row.size(); ++i) {
      std::string cell = row[i];
      if (i == 0 && cell.rfind("!differs!", 0) == 0) cell.erase(0, 9);
      out += (numeric(i) ? "<td class=\"num\">" : "<td>") + cell + "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  return out;
}

}  // namespace ballast::report
