// Building blocks of the project's self-contained HTML reports: escaping, a page with the shared
// print-friendly style sheet, tables. No external resources: a report opens offline and prints.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace ballast::report {

std::string html_escape(std::string_view text);
// A number for a table cell: `significant` digits (printf %g), "-" when it is not finite.
std::string number_cell(double v, int significant = 4);

// A whole page: <!DOCTYPE html>, UTF-8, the style sheet, `body` as given. A small inline script
// marks the page as loaded and counts script errors (data-js-errors on <html>) for headless checks.
std::string html_page(const std::string& title, const std::string& body);

// A table from already-escaped cells (cells may hold markup). Columns numeric_from .. numeric_to - 1
// are right-aligned. A row whose first cell starts with "!differs!" is highlighted (the marker is dropped).
std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                       size_t numeric_from = 1, size_t numeric_to = static_cast<size_t>(-1));

}  // namespace ballast::report
