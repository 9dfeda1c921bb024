// Test helper: locates /work/shared/reference/lunar_lander and reads its CSVs.
// Missing data is a test failure (never a skip): the fidelity tests are the point.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace col::envsim::testing {

// A CSV file as a header and rows of cells; Get reads a cell by column name.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::map<std::string, size_t> column;

  const std::string& Get(size_t row, const std::string& name) const {
    auto it = column.find(name);
    if (it == column.end()) {
      ADD_FAILURE() << "no column " << name;
      static const std::string kEmpty;
      return kEmpty;
    }
    return rows.at(row).at(it->second);
  }
  double Num(size_t row, const std::string& name) const { return std::stod(Get(row, name)); }
};

// The shared/ folder: $COL_SHARED_DIR, else $COL_SOURCE_DIR/../shared, else the
// parent of the checkout (worktrees live in /work/wt/NAME, shared/ in /work/shared).
inline std::filesystem::path SharedDir() {
  if (const char* d = std::getenv("COL_SHARED_DIR"); d && *d) return d;
  std::vector<std::filesystem::path> candidates;
  if (const char* s = std::getenv("COL_SOURCE_DIR"); s && *s) {
    candidates.push_back(std::filesystem::path(s) / ".." / "shared");
    candidates.push_back(std::filesystem::path(s) / ".." / ".." / "shared");
  }
  candidates.push_back("/work/shared");
  for (const auto& c : candidates) {
    if (std::filesystem::exists(c / "reference" / "lunar_lander")) return c;
  }
  return candidates.front();
}

inline std::filesystem::path LanderReferenceDir() {
  return SharedDir() / "reference" / "lunar_lander";
}

// Reads reference/lunar_lander/<name>; an unreadable file fails the test and yields no rows.
inline Csv ReadReferenceCsv(const std::string& name) {
  Csv csv;
  const std::filesystem::path path = LanderReferenceDir() / name;
  std::ifstream in(path);
  if (!in) {
    ADD_FAILURE() << "reference data missing: " << path
                  << " (set COL_SHARED_DIR to the folder holding reference/lunar_lander)";
    return csv;
  }
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (first) {
      csv.header = cells;
      for (size_t i = 0; i < cells.size(); ++i) csv.column[cells[i]] = i;
      first = false;
    } else {
      csv.rows.push_back(std::move(cells));
    }
  }
  if (csv.rows.empty()) ADD_FAILURE() << "reference data empty: " << path;
  return csv;
}

}  // namespace col::envsim::testing
