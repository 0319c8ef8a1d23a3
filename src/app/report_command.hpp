#pragma once
// Use case `intrude report DIR`: the figures and index.html of DIR/report/, drawn by
// report/intrude_report.py (matplotlib) from the CSV files of DIR/analysis/ alone.
#include <string>

namespace intrude {

// Throws InputError when DIR/analysis is missing or unreadable (the script exits 2), RunError
// when the plotting fails.
void write_report(const std::string& dir, bool quiet);

}  // namespace intrude
