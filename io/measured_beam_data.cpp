// CSV parsing of water-tank measurements: depth doses, profiles and factors.
#include "io/measured_beam_data.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/text_fields.h"

namespace vista {
namespace {

struct Csv {
  std::vector<std::vector<std::string>> rows;
  std::vector<int> lines;
};

Csv read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot open");
  Csv c;
  std::string line;
  bool header = true;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;  // column names
      continue;
    }
    std::vector<std::string> cells;
    std::string cell;
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"')
        quoted = !quoted;
      else if (ch == ',' && !quoted)
        cells.push_back(cell), cell.clear();
      else
        cell += ch;
    }
    cells.push_back(cell);
    c.rows.push_back(cells);
    c.lines.push_back(n);
  }
  return c;
}

double number(const std::string& s, const std::string& where) {
  return parse_number(s, where);
}

double field_side(const std::string& s, const std::string& where) {
  const auto x = s.find('x');
  if (x == std::string::npos) throw InputError(where, "field '" + s + "' is not like 10x10");
  const double a = number(s.substr(0, x), where), b = number(s.substr(x + 1), where);
  if (a != b) throw InputError(where, "only square fields are supported, not " + s);
  return 10.0 * a;  // cm -> mm
}

}  // namespace

MeasuredBeamData read_measured_beam_data(const std::filesystem::path& dir) {
  MeasuredBeamData d;
  d.source = dir.filename().string() + " (Elekta 6 MV, SSD 90 cm, pymedphys test data)";
  {
    const auto path = dir / "elekta_6MV_ssd90_pdd.csv";
    const Csv c = read_csv(path);
    DepthDoseCurve f5{50.0, 900.0, {}, {}}, f10{100.0, 900.0, {}, {}};
    for (size_t r = 0; r < c.rows.size(); ++r) {
      const std::string at = path.string() + ":" + std::to_string(c.lines[r]);
      if (c.rows[r].size() != 3) throw InputError(at, "expected depth, 5x5 and 10x10 columns");
      const double depth = number(c.rows[r][0], at);
      f5.depth_mm.push_back(depth);
      f5.percent.push_back(number(c.rows[r][1], at));
      f10.depth_mm.push_back(depth);
      f10.percent.push_back(number(c.rows[r][2], at));
    }
    if (f5.depth_mm.size() < 10) throw InputError(path.string(), "too few depths");
    d.depth_doses = {f5, f10};
  }
  {
    const auto path = dir / "elekta_6MV_ssd90_profiles.csv";
    const Csv c = read_csv(path);
    for (size_t r = 0; r < c.rows.size(); ++r) {
      const std::string at = path.string() + ":" + std::to_string(c.lines[r]);
      const auto& row = c.rows[r];
      if (row.size() != 5) throw InputError(at, "expected field, axis, depth, position, dose");
      const double field = field_side(row[0], at), depth = number(row[2], at);
      const bool jaws = row[1].rfind("inplane", 0) == 0;
      if (!jaws && row[1].rfind("crossplane", 0) != 0)
        throw InputError(at, "axis '" + row[1] + "' is neither inplane nor crossplane");
      if (d.profiles.empty() || d.profiles.back().field_mm != field ||
          d.profiles.back().depth_mm != depth || d.profiles.back().along_jaws != jaws)
        d.profiles.push_back({field, 900.0, depth, jaws, {}, {}});
      d.profiles.back().position_mm.push_back(number(row[3], at));
      d.profiles.back().percent.push_back(number(row[4], at));
    }
  }
  {
    const auto path = dir / "elekta_6MV_dosimetry_factors.csv";
    const Csv c = read_csv(path);
    for (size_t r = 0; r < c.rows.size(); ++r) {
      const std::string at = path.string() + ":" + std::to_string(c.lines[r]);
      if (c.rows[r].size() < 2) throw InputError(at, "expected quantity, value");
      d.factors[c.rows[r][0]] = number(c.rows[r][1], at);
    }
  }
  return d;
}

}  // namespace vista
